smartway_library(runs
  SOURCES navigators.cpp robot_state.cpp robot_step.cpp top_down.cpp vln_evaluation.cpp
  DEPS smartway_core smartway_sim smartway_data smartway_model smartway_eval smartway_llm smartway_nav
       smartway_mllm
  TORCH)
