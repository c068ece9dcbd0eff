"""report layer of hybridverify."""
