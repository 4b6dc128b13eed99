"""The LaTeX backend: the document a person reads. It has no identifiers of its own to reserve:
names reach it through the document's printer."""
