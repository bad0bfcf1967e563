# navigate_step on a TurtleBot 4 with an OAK-D Pro (README: "Driving a TurtleBot 4").
#   navigate_step --config configs/robot/navigate_step.yaml --images /tmp/pano --state /tmp/ep.json \
#       --instruction "Walk past the sofa and stop at the fridge."
camera: {include: ../camera/turtlebot4_oakd_pro.yaml}
checkpoint: runs/demo/train_turtlebot/checkpoints/best.pt   # robot-matched (configs/waypoint/turtlebot.yaml)
candidates: predicted            # predicted | free_space | uniform
navigator:
  type: mllm
  prompts: configs/prompts/plus
  backtrack: last
  fallback: stop
  tagger: {type: none}           # or {type: torchscript, model: ram.pt, labels: ram_labels.txt}
llm: {include: ../llm/openai.yaml}
