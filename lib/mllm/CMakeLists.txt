smartway_library(mllm
  SOURCES mllm_navigator.cpp prompt.cpp python_repr.cpp reply_parser.cpp smartway_prompt.cpp
  DEPS smartway_core smartway_eval smartway_nav smartway_llm)
