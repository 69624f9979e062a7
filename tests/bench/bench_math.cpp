// Benchmarks of the orientation math (filled by issue 2).
