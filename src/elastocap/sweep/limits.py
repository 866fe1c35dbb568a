"""Size limits of a sweep, in a module of their own so that the command line reads them cheaply."""

#: largest number of points one sweep may hold (a guard against typos such as 1e6 x 1e6)
MAX_POINTS = 10_000_000
#: most local worker processes a sweep may start (a guard against typos such as --workers 10000)
MAX_LOCAL_WORKERS = 256
