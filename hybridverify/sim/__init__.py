"""sim layer of hybridverify."""
