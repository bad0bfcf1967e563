#pragma once
// Layer mllm: Python's repr() and str() as SmartWay-Code's prompt manager prints them (f-strings
// of lists and of parsed replies), so the smartway style sends upstream's bytes. Pure functions.
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace smartway::mllm {

/// Python's repr() of a str (quotes chosen as CPython chooses them; \\ \n \r \t; every code point
/// str.isprintable() rejects escaped as \\xhh, \\uhhhh or \\Uhhhhhhhh: the controls, the format
/// characters, the separators other than ' ', private use and unassigned code points; the rest of
/// UTF-8 kept as is) and of a list of them. Which code points are unassigned follows CPython 3.11's
/// Unicode database (pythonReprUnicodeVersion(); lib/mllm/python_nonprintable.inc, written by
/// scripts/gen_python_nonprintable.py). SmartWay-Code names no Python version (ours: Debian 12's);
/// Python 3.9 and 3.10 (Unicode 13.0) also escape what Unicode 14.0 assigned, 3.8 (12.1) what
/// 13.0 and 14.0 did.
std::string pythonRepr(const std::string& text);
std::string pythonListRepr(const std::vector<std::string>& items);
/// The Unicode version of pythonRepr's table ("14.0.0").
const char* pythonReprUnicodeVersion();
/// Python's str() of a value json.loads made: what an f-string prints of a parsed reply value
/// (SmartWay-Code one_stage_prompt_manager.py:245 prints the plan so). A string as it is; else
/// its repr: True / False / None, ints in decimal, floats as repr(float) (the shortest digits
/// that round-trip, exponent form below 1e-4 and from 1e16), lists and dicts (keys in the reply's
/// order) with their items' repr. pythonStrOfJson throws InputError on text that is not JSON.
std::string pythonStr(const nlohmann::ordered_json& value);
/// json.loads(text) as SmartWay-Code reads a reply (base_il_trainer.py:463): strict JSON, plus
/// what Python's json module adds: NaN, Infinity and -Infinity, floats that overflow to +-inf
/// (float()'s rule), integers of any size (one beyond 64 bits is kept as its decimal digits in a
/// binary value, which no JSON text makes, and pythonStr prints them), a repeated key's last
/// value in its first place. Throws InputError where json.loads raises: bad JSON, a leading BOM
/// or a NUL byte anywhere (nlohmann alone would skip the BOM and stop at the NUL),
/// nesting past 900 levels (ours: Python's RecursionError comes near 1000). A lone surrogate
/// escape ("\ud800"), which Python keeps and UTF-8 cannot hold, reads as U+FFFD
/// (core::withLoneSurrogatesReplaced, ours): the rest of the reply reads as json.loads reads it.
nlohmann::ordered_json pythonJsonLoads(const std::string& text);
/// pythonStr(pythonJsonLoads(text)) (fuzzing and tests).
std::string pythonStrOfJson(const std::string& json_text);

}  // namespace smartway::mllm
