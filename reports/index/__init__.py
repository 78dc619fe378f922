"""``diffobs report DIR``: an experiment's index page, a folder's pages and their indexes,
the link back each page gives, and the table of checked claims (``diffobs checks``)."""
