"""The offline reasoner: deterministic rules, a category lexicon and an optional embedding matcher."""
