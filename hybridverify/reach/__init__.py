"""reach layer of hybridverify."""
