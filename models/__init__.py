"""The neutral records every other part of jawport reads: the jaw model (bodies, markers,
muscles, groups in ArtiSynth's frame and mm), its ArtiSynth configuration, the ported model
(Millard parameters and the TMJ), the frame and unit conversion to SI, and the shipped data
(``hannam2008/``, Appendix A).

No class here knows an output format. Imports joints (the TMJ types) and errors only.
"""
