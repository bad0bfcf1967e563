# GPT-4o through OpenAI's API (SmartWay's MLLM). The key is read from $OPENAI_API_KEY and never
# written anywhere. Replies are cached in SQLite: a rerun replays for free.
base_url: https://api.openai.com/v1
model: gpt-4o-2024-08-06
api_key_env: OPENAI_API_KEY
temperature: 0
max_tokens: 1000
structured_output: true     # JSON schema via response_format (gpt-4o-2024-08-06 and later)
image_detail: low           # 85 tokens per image on gpt-4o
image_format: jpeg
jpeg_quality: 85
max_images: 20              # MapGPT's cap per request
max_concurrency: 8          # requests in flight, all workers together
connect_timeout_s: 10
timeout_s: 120
max_retries: 5
retry_base_s: 1.0
retry_max_s: 60
cache: write                # write | read (replay only, never call) | off
cache_file: data/cache/llm_responses.sqlite
