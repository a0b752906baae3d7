"""A run's effective config at its velocity: the profile's, or that of its velocity band.

A profile may state knobs per velocity (`by_velocity`: bands from a velocity up, each with the
overrides it needs, such as a stiffer E where impacts would otherwise overlap the grains too much);
analysis.config resolves every band into a complete config, kept in config["derived"]["bands"].
Every side that runs or reads a run (the YADE scene, the analysis, the kept-run checks) takes the
run's config from here, so a band is never applied in one place and not in another.
"""


def for_velocity(cfg, v):
    """The config of a run at velocity v: the last band whose from_v <= v, else the profile's own."""
    out = cfg
    for band in (cfg.get("derived") or {}).get("bands") or []:
        if v >= band["from_v"] * (1 - 1e-12):
            out = band["config"]
    return out
