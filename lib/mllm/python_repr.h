#pragma once
// Layer mllm: Python's repr() and str() as SmartWay-Code's prompt manager prints them (f-strings
// of lists and of parsed replies), so the smartway style sends upstream's bytes. Pure functions.
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace smartway::mllm {

/// Python's repr() of a str (quotes chosen as CPython chooses them; \\ \n \r \t, the other C0
/// and C1 controls, the non-ASCII space and line separators, the common format characters and
/// the private-use area escaped as CPython escapes what str.isprintable() rejects; other
/// non-ASCII UTF-8 kept as is, unassigned code points included, which CPython would escape) and
/// of a list of them.
std::string pythonRepr(const std::string& text);
std::string pythonListRepr(const std::vector<std::string>& items);
/// Python's str() of a value json.loads made: what an f-string prints of a parsed reply value
/// (SmartWay-Code one_stage_prompt_manager.py:245 prints the plan so). A string as it is; else
/// its repr: True / False / None, ints in decimal, floats as repr(float) (the shortest digits
/// that round-trip, exponent form below 1e-4 and from 1e16), lists and dicts (keys in the reply's
/// order) with their items' repr. pythonStrOfJson throws InputError on text that is not JSON.
std::string pythonStr(const nlohmann::ordered_json& value);
/// pythonStr of the JSON text (fuzzing and tests).
std::string pythonStrOfJson(const std::string& json_text);

}  // namespace smartway::mllm
