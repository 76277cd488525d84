"""Scenario files: field types, the tables of every section, loading with
``extends`` and ``--set``, the relations between fields, the TOML writer and
the generated format reference."""
