"""Tables, figures and the index of a shearfarm sweep database (see reports/make_report.py)."""
