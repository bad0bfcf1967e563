smartway_library(nav
  SOURCES episode.cpp episode_generator.cpp mllm_navigator.cpp navigator.cpp prompt.cpp reply_parser.cpp runner.cpp
          smartway_prompt.cpp
          robot_state.cpp robot_step.cpp scene_assets.cpp tagger.cpp top_down.cpp vln_evaluation.cpp
  DEPS smartway_core smartway_sim smartway_data smartway_model smartway_eval smartway_llm ZLIB::ZLIB
  TORCH)
