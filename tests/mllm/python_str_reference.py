"""What SmartWay-Code's prompt manager prints of a reply value: str(json.loads(text)), for
tests/mllm/python_repr_test.cpp. One JSON text per input line; one JSON line out for each:
    the str() as a JSON string;
    null  where json.loads refuses the text;
    (a lone surrogate in the value as U+FFFD, as pythonJsonLoads reads it: UTF-8 cannot hold one);
    0     where it holds an unassigned code point (repr() escapes those; pythonRepr keeps them).
Usage: python3 python_str_reference.py IN.jsonl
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


def main():
    for line in open(sys.argv[1], encoding="utf-8"):
        try:
            value = json.loads(line)
        except ValueError:
            print("null")
            continue
        value = without_lone_surrogates(value)
        chars = json.dumps(value, ensure_ascii=False)
        if any(unicodedata.category(c) == "Cn" for c in chars):
            print("0")
            continue
        print(json.dumps(str(value)))


if __name__ == "__main__":
    main()
