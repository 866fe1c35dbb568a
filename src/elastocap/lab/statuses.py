"""The statuses of a protocol run and the constants they are defined by (no imports: the command
line's help reads them while its parser is built).  :mod:`elastocap.lab.conditions` explains them."""

#: the statuses of a protocol run and what each means, in one line (module docstring; ``lab run --help``)
STATUSES = {
    "completed": "every step ran to its end",
    "detached": "the bridge let go: under gap control its force fell below DETACHED_FRACTION of its peak "
    "(the model has no rupture), under a hanging load the plate fell away to the gap limit",
    "gap_limit": "the clamp reached the gap limit ([run] detach_gap, default 0.15 L, where the thin-gap "
    "model ends) while the bridge still held more than DETACHED_FRACTION of its peak force",
    "flooded": "the meniscus reached the clamp, or the run ended at a gap where the statics have no "
    "equilibrium: the drop is spreading to the clamp",
    "failed": "the integrator stopped (the message says why)",
}
#: clamp height / clamp radius of the default gap limit (module docstring, ``gap_limit``)
DETACH_ASPECT = 0.15
#: under gap control the bridge counts as detached when its force falls below this fraction of
#: its peak.  The paper's balance followed the bridges down to about 0.1 mN before they ruptured,
#: against peaks of 40-50 mN (section 'Experiments': forces of 0.1-50 mN at gaps of 0.4-2 mm),
#: i.e. to 0.2-0.3 % of the peak.  With 0.3 % the model's three experiments (retracting at 5 um/s
#: after the hold) detach at 1.84, 1.82 and 1.97 mm, where the paper's retractions end; after the
#: sheet comes off contact (0.9 mm, the force dropping from the 46-51 mN peak to 1.3 %) what pulls
#: is the weak bridge of a nearly rigid gap (``F ~ 2/H_inf^2``, eq:RigidForce).  A bridge still
#: holding a tenth of its peak never counts as detached.
DETACHED_FRACTION = 0.003
#: a force above the static capacity by more than this relative amount is reported (the
#: dynamics settle on the statics to about 1e-9; this leaves room for that, not for more)
CAPACITY_TOLERANCE = 1e-6
