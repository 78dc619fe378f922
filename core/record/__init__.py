"""A run in MCAP, written and read back: the channel contract, the writer, bulk JSON encoding
of rows, the Foxglove topics and the provenance record; the scan of a file's records, its
message indexes, its summary and statistics."""
