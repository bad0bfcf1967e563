# A local OpenAI-compatible server: vLLM (vllm serve Qwen/Qwen2-VL-7B-Instruct --port 8000),
# llama.cpp (llama-server -m model.gguf --mmproj mmproj.gguf --port 8000) or Ollama
# (base_url http://localhost:11434/v1, model e.g. llava:13b). No key; cost is not priced.
include: openai.yaml
base_url: http://localhost:8000/v1
model: Qwen/Qwen2-VL-7B-Instruct
api_key_env: ""
structured_output: false    # not every server takes response_format json_schema; the parser copes
max_concurrency: 4
