"""Parameter sets taken from papers, each in a module named after its source."""
