"""Writing a run to MCAP: the channel contract, the writer, bulk JSON encoding of rows, the
Foxglove topics and the provenance record."""
