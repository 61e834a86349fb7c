"""One module per file format jawport writes (and reads back): the OpenSim model document
(with the saloon-door additions and the shared XML pieces), DART's ``.skel`` (with the saloon
door), OpenSim storage files, the muscle-properties table and the conversion manifest.

Writers build documents from the ported model (or its SI description) without an engine import
and write atomically; readers name file and line in their errors. Imports models, joints,
muscles and :mod:`jawport.porting.ported.port_spec`; imported by engines, conversion and the commands.
"""
