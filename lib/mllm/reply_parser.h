#pragma once
// Layer mllm: the MLLM navigator: prompts, the reply parser, the navigator and its traces.
// Never renders, runs a network or orchestrates a run.
//
// Reads the action out of an MLLM's reply, as real replies come: JSON (bare, in a code fence,
// inside prose), "Action: C", "**Action:** (C)", lower case, "Option C", the option's text
// instead of its letter ("Stop", "move back ..."), trailing prose. Pure function of the text.
#include <string>
#include <vector>

namespace smartway::mllm {

struct ParsedReply {
  bool ok = false;
  int option = -1;  ///< index into the options (letter A = 0)
  std::string thought,
      plan;           ///< "thought" / "new_planning", or the Thought: / New Planning: sections
  std::string error;  ///< why it is unusable, phrased for the model (when !ok)
  std::string how;    ///< json, action_line, parenthesised, option_text: how the action was found
};

/// `options` are the option texts in letter order (as the prompt showed them).
ParsedReply parseReply(const std::string& reply, const std::vector<std::string>& options);

}  // namespace smartway::mllm
