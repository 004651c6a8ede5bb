"""Files for and from other tools (CalculiX decks and results)."""
