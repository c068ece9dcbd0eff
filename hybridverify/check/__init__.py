"""check layer of hybridverify."""
