"""One module per `sila-orchestrate` subcommand.

Each module defines `NAME`, `HELP`, `add_arguments(parser)` and `run(args) -> int`.
`orchestrator.cli` discovers them, so adding a command never touches the CLI module.
"""
