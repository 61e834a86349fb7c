"""``jawport fmu build`` compiles with the C compiler the user names."""

from __future__ import annotations


def test_fmu_build_compiles_with_the_compiler_named_by_cc(thesis_port, tmp_path, monkeypatch):
    from jawport.fmu.build import build_fmu

    log = tmp_path / "calls.txt"
    wrapper = tmp_path / "my-cc"
    wrapper.write_text(f'#!/bin/sh\necho "$@" >> {log}\nexec gcc "$@"\n')
    wrapper.chmod(0o755)
    monkeypatch.setenv("CC", f"{wrapper}")
    build_fmu(thesis_port, tmp_path / "jaw.fmu")
    assert "-shared" in log.read_text()
