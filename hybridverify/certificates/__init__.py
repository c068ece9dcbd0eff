"""certificates layer of hybridverify."""
