"""data layer of hybridverify."""
