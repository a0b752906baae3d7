# quick with a second realisation (the bed shifted periodically by half its length in x), so that
# Figure 3's points carry the spread over realisations instead of one run's block SE. Everything
# else is quick's; the cost is quick's runs twice (about 3 h on two cores, docs/record/convergence.md).
# The x0 runs are quick's own (same config, same bed key): a checkout that has quick's runs can
# copy them instead of recomputing them.
profile: quick-r2
inherits: quick

drag:
  shifts_x_dp: [0.0, 10.0]
