# SmartWay's MLLM navigator (GPT-4o, history-aware single-expert prompt, backtracking) on the
# Open-Nav protocol. export OPENAI_API_KEY=... first (a local server: configs/vln/mllm_local.yaml).
#   eval_vln --config configs/vln/mllm.yaml --out runs/vln_mllm
# Table IV's "without backtrack" row: --set navigator.backtrack=off
include: opennav.yaml
navigator:
  type: mllm
  prompts: configs/prompts/plus
  backtrack: last           # last | off | any (also "move back to place k")
  fallback: stop            # after an unusable reply and one re-ask: stop | forward
  images: true
  trace_images: true
  tagger: {type: semantic}  # semantic | none | torchscript {model, labels, threshold, input_px}
llm: {include: ../llm/openai.yaml}
