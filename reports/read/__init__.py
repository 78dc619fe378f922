"""Reading a run back: its MCAP file parsed (metadata, counts, signal columns), the text
``diffobs info`` prints, the copy ``diffobs recover`` makes of a ``.part``, where a report goes."""
