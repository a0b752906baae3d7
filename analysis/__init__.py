"""Analysis side of the intruder-drag project (runs in the project's venv).

`analysis.config` is deliberately stdlib + PyYAML only, so that it also runs
under Debian's python3 if ever needed; the YADE processes read the resolved
JSON it writes, never the YAML.
"""
