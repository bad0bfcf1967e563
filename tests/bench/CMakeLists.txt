# Benchmarks (Google Benchmark), one binary per subsystem.
smartway_bench(sim DEPS smartway_sim)
smartway_bench(data DEPS smartway_data)
smartway_bench(model DEPS smartway_model TORCH)
smartway_bench(train DEPS smartway_train TORCH)
smartway_bench(nav DEPS smartway_runs smartway_llm_server TORCH)
