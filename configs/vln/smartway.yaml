# SmartWay's own evaluation, rule for rule (sxyxs/SmartWay-Code 97af4df; README "Protocols"), on
# the embedded default: the smartway protocol (STOP from the third decision, success = STOP and
# NE <= 3 m, 20 env steps, NE / OSR at the move ends, nDTW by fastdtw) and the smartway prompt
# style (upstream's option text and order, "Image k:" parts, json_object, 600 tokens, exact-letter
# replies with upstream's index-0 rule, the blind backtrack). GPT-4o: export OPENAI_API_KEY=...
#   eval_vln --config configs/vln/smartway.yaml --out runs/vln_smartway
# The authors' exact wording: scripts/import_prompts.py SmartWay-Code/ prompts/ and
# --set navigator.prompts=prompts
include: opennav.yaml
vln: {protocol: smartway, candidates: predicted, max_navigator_steps: 20}
navigator:
  type: mllm
  style: smartway
  prompts: configs/prompts/smartway
  backtrack: last
  images: true
  trace_images: true
  tagger: {type: semantic}  # RAM++ on real data: configs/vln/smartway_r2r_ce.yaml
llm:
  include: ../llm/openai.yaml
  jpeg_quality: 75          # PIL's default, what api.py:40's image.save(format="JPEG") writes
