# Benchmarks of tangle (google benchmark). None are defined yet.
