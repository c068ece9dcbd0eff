"""control layer of hybridverify."""
