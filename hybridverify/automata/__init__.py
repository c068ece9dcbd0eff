"""automata layer of hybridverify."""
