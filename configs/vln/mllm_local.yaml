# The MLLM navigator with a local OpenAI-compatible server (vLLM, llama.cpp, Ollama; see
# configs/llm/local.yaml), no key, no cost:
#   eval_vln --config configs/vln/mllm_local.yaml --out runs/vln_mllm_local
include: mllm.yaml
llm: {include: ../llm/local.yaml}
