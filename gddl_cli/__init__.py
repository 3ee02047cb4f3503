"""The `gddl` command line: the one package above every layer (gddl_lang, planner). Each
subcommand is a module with `add_parser(subparsers)` (which sets `func=run`) and
`run(args) -> int`; `gddl_cli.main` lists them."""
