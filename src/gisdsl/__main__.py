"""`python -m gisdsl`: the same as the `gisdsl` command (for a resume command that works
where the script is not on PATH)."""

from gisdsl.cli import main

main()
