"""Dataset statistics for PedRec-format and real datasets: numbers, plots and a report (`simgen stats`)."""
