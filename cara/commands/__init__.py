"""Sub-commands of the `cara` CLI: one module each, with add_arguments() and run()."""
