"""The ``afv-ride`` command-line tool: one module per subcommand."""
