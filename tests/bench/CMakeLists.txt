# Benchmarks (Google Benchmark), one binary per subsystem.
