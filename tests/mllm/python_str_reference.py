"""What SmartWay-Code's prompt manager prints of a reply value: str(json.loads(text)), for
tests/mllm/python_repr_test.cpp. One JSON text per input line; one JSON line out for each:
    the str() as a JSON string;
    null  where json.loads refuses the text;
    false where the value holds a lone surrogate (pythonJsonLoads refuses those);
    0     where it holds an unassigned code point (repr() escapes those; pythonRepr keeps them).
Usage: python3 python_str_reference.py IN.jsonl
"""
import json
import sys
import unicodedata


def main():
    for line in open(sys.argv[1], encoding="utf-8"):
        try:
            value = json.loads(line)
        except ValueError:
            print("null")
            continue
        try:
            chars = json.dumps(value, ensure_ascii=False)
            chars.encode("utf-8")
        except UnicodeEncodeError:
            print("false")
            continue
        if any(unicodedata.category(c) == "Cn" for c in chars):
            print("0")
            continue
        print(json.dumps(str(value)))


if __name__ == "__main__":
    main()
