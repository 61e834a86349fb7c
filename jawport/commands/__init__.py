"""The command line's subcommands, one module each (``convert``, ``simulate``, ``fmu``,
``inverse``, ``report``): argument parsing and one call into the library per command.

Only :mod:`jawport.cli` imports these modules; nothing in the library does. Each module defines
``add_parser(subparsers)`` and a handler that returns the exit code.
"""
