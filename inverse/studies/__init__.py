"""The named inverse studies of the thesis: the toy model (ch. 3), sleep bruxism (ch. 4) and the
lateral pterygoid compartments (ch. 5), built on the Hannam jaw, and :mod:`~.catalogue`, the
table that the command line and the report run them from. Imports the inverse core, models
and porting.
"""
