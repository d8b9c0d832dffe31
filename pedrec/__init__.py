"""pedrec: the PedRec skeleton and conventions, dataset format and readers, PedRecNet."""

__version__ = "0.1.0"
