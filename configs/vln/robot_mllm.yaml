# Table IV with the MLLM navigator (GPT-4o): the robot protocol of robot.yaml, the navigator of
# mllm.yaml. export OPENAI_API_KEY=... first; the "without backtracking" row:
#   eval_vln --config configs/vln/robot_mllm.yaml --set navigator.backtrack=off --out runs/robot_no_bt
include: robot.yaml
navigator:
  type: mllm
  prompts: configs/prompts/plus
  backtrack: last
  fallback: stop
  images: true
  trace_images: true
  tagger: {type: semantic}
llm: {include: ../llm/openai.yaml}
