# benchmarks, one per module
