"""Dataset processing (``acts-hough process``): shards of ColliderML-style Parquet or
event-display JSON (acts_hough.io) in; seeds, peaks and the paper's metrics out.

``process`` (the command and its run), ``worker`` (one shard), ``event`` (one event),
``pool`` / ``cluster`` (where the shards run), ``outputs`` (a shard's files),
``summary`` (the run's), ``options`` (and their fingerprint), ``resume`` (lock,
checksums), ``settings`` (the seeder's configuration from a preset and ``--set``).
"""
