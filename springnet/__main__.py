"""``python -m springnet`` runs the command-line tool."""

from .cli import main

main()
