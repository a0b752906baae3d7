"""The YADE scenes (Debian python3 + YADE): the bed (bed.py) and the drag run (drag.py)."""
