"""One module per `raymarch` command: its body, calling the library (cli.py keeps the parser)."""
