"""cli layer of hybridverify."""
