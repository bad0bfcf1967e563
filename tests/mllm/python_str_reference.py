"""What SmartWay-Code's prompt manager prints of a reply value: str(json.loads(text)), for
tests/mllm/python_repr_test.cpp. The first line out is this Python's Unicode version (what
repr() escapes follows it). Then, for IN.jsonl (one JSON text per line), one JSON line for each:
    the str() as a JSON string, a lone surrogate in the value as U+FFFD (as pythonJsonLoads reads
    it: UTF-8 cannot hold one);
    null  where json.loads refuses the text.
With --every-code-point instead: repr() of every code point from U+0080 up, surrogates aside, in
strings of 256 consecutive ones, one JSON string per line (ensure_ascii, so the line is ASCII).
Usage: python3 python_str_reference.py IN.jsonl | --every-code-point
"""
import json
import sys
import unicodedata


def without_lone_surrogates(value):
    """The value with each lone surrogate as U+FFFD (keys too, a key that then repeats keeping its
    first place and the last value, as a dict built in order does)."""
    if isinstance(value, str):
        return value.encode("utf-16-le", "surrogatepass").decode("utf-16-le", "replace")
    if isinstance(value, list):
        return [without_lone_surrogates(v) for v in value]
    if isinstance(value, dict):
        return {without_lone_surrogates(k): without_lone_surrogates(v) for k, v in value.items()}
    return value


def every_code_point():
    for start in range(0x80, 0x110000, 256):
        text = "".join(chr(cp) for cp in range(start, min(start + 256, 0x110000))
                       if not 0xD800 <= cp <= 0xDFFF)
        if text:
            print(json.dumps(repr(text)))


def main():
    print(unicodedata.unidata_version)
    if sys.argv[1] == "--every-code-point":
        every_code_point()
        return
    for line in open(sys.argv[1], encoding="utf-8"):
        try:
            value = json.loads(line)
        except ValueError:
            print("null")
            continue
        print(json.dumps(str(without_lone_surrogates(value))))


if __name__ == "__main__":
    main()
