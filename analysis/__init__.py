"""The pipeline's analysis side (the project's venv): the config, the solver commands, the fits,
figures and summary of a sweep. The studies (studies/) and the kept-data tools (kept/) build on it;
it imports neither (tests/test_boundary.py).

`analysis.config` is deliberately stdlib + PyYAML only, so that it also runs
under Debian's python3 if ever needed; the YADE processes read the resolved
JSON it writes, never the YAML.
"""
