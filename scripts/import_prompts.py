#!/usr/bin/env python3
"""Writes the authors' exact prompt strings into a smartway template folder.

    python3 scripts/import_prompts.py PATH/TO/SmartWay-Code OUT_DIR
    eval_vln --config configs/vln/smartway.yaml --set navigator.prompts=OUT_DIR ...

The project ships configs/prompts/smartway/ in its own words (same eight blocks, same order,
same rules). With a checkout of sxyxs/SmartWay-Code (97af4df), this script reads
vlnce_baselines/GPT/one_stage_prompt_manager.py and vlnce_baselines/GPT/api.py with Python's
`ast` (nothing of them is run) and writes system.txt, step.txt and phrases.txt in the layout
mllm/smartway_prompt.h reads, so the requests carry the authors' text byte for byte.
Exit 2 when a file or an expected string is missing (a different upstream revision).
"""
import ast
import sys
from pathlib import Path

PLACEHOLDERS = {  # upstream expressions -> our template placeholders
    "instruction": "{{instruction}}",
    "self.history[i]": "{{history}}",
    "init_history": "{{history}}",
    "self.planning[i][-1]": "{{planning}}",
    "str(t)": "{{step}}",
    "action_options_batch[i]": "{{options}}",
    "node_index": "{{place}}",
    "res_list[j]": "{{tags}}",
    "img_id[i]": "{{place}}",
    "i": "{{place}}",
    "last_action": "{{action}}",
}


class ImportError_(Exception):
    pass


def text_of(node, names=None, placeholders=PLACEHOLDERS):
    """A string expression as text: constants, `+` of strings, f-strings (fields named by
    `names` are substituted, the rest become placeholders)."""
    names = names or {}
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return node.value
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Add):
        return text_of(node.left, names, placeholders) + text_of(node.right, names, placeholders)
    if isinstance(node, ast.JoinedStr):
        out = []
        for part in node.values:
            if isinstance(part, ast.Constant):
                out.append(part.value)
                continue
            expr = ast.unparse(part.value)
            if expr in names:
                out.append(names[expr])
            elif expr in placeholders:
                out.append(placeholders[expr])
            else:
                raise ImportError_(f"unexpected field {{{expr}}} in an f-string")
        return "".join(out)
    raise ImportError_(f"not a string expression: {ast.unparse(node)}")


def function(tree, name):
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef) and node.name == name:
            return node
    raise ImportError_(f"no function {name}()")


def assignments(func):
    """Simple `name = <string>` assignments of a function body, in order."""
    out = {}
    for node in ast.walk(func):
        if isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(node.targets[0], ast.Name):
            out[node.targets[0].id] = node.value
    return out


def import_prompts(checkout: Path):
    pm_file = checkout / "vlnce_baselines/GPT/one_stage_prompt_manager.py"
    api_file = checkout / "vlnce_baselines/GPT/api.py"
    for f in (pm_file, api_file):
        if not f.is_file():
            raise ImportError_(f"{f} not found (give the root of a SmartWay-Code checkout)")
    pm = ast.parse(pm_file.read_text(encoding="utf-8"))
    api = ast.parse(api_file.read_text(encoding="utf-8"))

    # The system prompt: the blocks of make_r2r_json_prompts joined as its task_description.
    prompts = function(pm, "make_r2r_json_prompts")
    assigned = assignments(prompts)
    block_names = ["background", "background_supp", "instr_des", "history", "pre_planning", "option",
                   "return_policy", "requirement", "thought"]
    blocks = {}
    for name in block_names:
        if name not in assigned:
            raise ImportError_(f"make_r2r_json_prompts has no `{name} = ...`")
        blocks[name] = text_of(assigned[name])
    if "task_description" not in assigned:
        raise ImportError_("make_r2r_json_prompts has no task_description")
    system = text_of(assigned["task_description"], names=blocks)
    first_history = text_of(assigned["init_history"])

    # The user text: the t > 0 f-string (the t == 0 one differs only in its history field).
    step_templates = [text_of(n) for n in ast.walk(prompts)
                      if isinstance(n, ast.JoinedStr) and "Instruction:" in ast.unparse(n)]
    if not step_templates or any(t != step_templates[0] for t in step_templates):
        raise ImportError_("the step prompt f-strings of make_r2r_json_prompts are missing or differ")
    step = step_templates[0]

    # Turn words, in get_action_concept_backtrack's order.
    turns = [n.value.value for n in ast.walk(function(pm, "get_action_concept_backtrack"))
             if isinstance(n, ast.Return) and isinstance(n.value, ast.Constant)]
    if len(turns) != 6:
        raise ImportError_(f"get_action_concept_backtrack returns {len(turns)} words, 6 expected")

    # Options: the backtrack text and the candidate option (direction + f-string).
    candidates = function(pm, "make_action_prompt_backtrackv2")
    backtrack = option = None
    for node in ast.walk(candidates):
        if isinstance(node, ast.Assign) and ast.unparse(node.targets[0]) == "action_text":
            value = node.value
            if isinstance(value, ast.BinOp) and ast.unparse(value.left) == "direction":
                option = "{{direction}}" + text_of(value.right)
            else:
                backtrack = text_of(value)
    if backtrack is None or option is None:
        raise ImportError_("make_action_prompt_backtrackv2: no backtrack or candidate action_text")

    stop = None
    for node in ast.walk(function(pm, "make_action_options_backtrack")):
        if isinstance(node, ast.List) and len(node.elts) == 1 and isinstance(node.elts[0], ast.Constant):
            stop = node.elts[0].value
    if stop is None:
        raise ImportError_("make_action_options_backtrack: no ['stop'] list")

    history_step = None
    for node in ast.walk(function(pm, "make_history")):
        if isinstance(node, ast.JoinedStr):
            text = text_of(node)
            if text.startswith("step "):
                history_step = text
    if history_step is None:
        raise ImportError_("make_history: no `step {t}: {action}` f-string")

    first_planning = None
    for node in ast.walk(function(pm, "__init__")):
        if isinstance(node, ast.Assign) and ast.unparse(node.targets[0]) == "self.planning":
            first_planning = ast.literal_eval(node.value)[0][0]
    no_plan = None
    for node in ast.walk(function(pm, "parse_json_planning")):
        if isinstance(node, ast.Assign) and ast.unparse(node.targets[0]) == "planning" and isinstance(node.value, ast.Constant):
            no_plan = node.value.value
    if first_planning is None or no_plan is None:
        raise ImportError_("no initial planning (__init__) or no-plan text (parse_json_planning)")

    labels = {text_of(n) for n in ast.walk(function(api, "gpt_infer_back_track"))
              if isinstance(n, ast.JoinedStr) and ast.unparse(n).startswith("f'Image")}
    if len(labels) != 1:
        raise ImportError_(f"api.py gpt_infer_back_track: {len(labels)} image label forms, 1 expected")
    image_label = labels.pop()

    phrases = {"option": option, "stop": stop, "backtrack": backtrack, "image_label": image_label,
               "first_history": first_history, "first_planning": first_planning, "no_plan": no_plan,
               "history_step": history_step, "forward": turns[0], "slight_left": turns[1],
               "sharp_left": turns[2], "around": turns[3], "sharp_right": turns[4], "slight_right": turns[5]}
    for key, value in phrases.items():
        if "\n" in value:
            raise ImportError_(f"phrase {key} spans lines; phrases.txt holds one line per key")
    return system, step, phrases


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    checkout, out = Path(argv[1]), Path(argv[2])
    try:
        system, step, phrases = import_prompts(checkout)
    except (ImportError_, SyntaxError, ValueError) as e:
        print(f"import_prompts: {e}", file=sys.stderr)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    # One final newline per file, which the loader drops: the texts stay byte-exact.
    for name, text in (("system.txt", system), ("step.txt", step)):
        tmp = out / (name + ".tmp")
        tmp.write_text(text + "\n", encoding="utf-8")
        tmp.replace(out / name)
    lines = ["# Imported by scripts/import_prompts.py from " + str(checkout)]
    lines += [f"{k}: {v}" for k, v in phrases.items()]
    tmp = out / "phrases.txt.tmp"
    tmp.write_text("\n".join(lines) + "\n", encoding="utf-8")
    tmp.replace(out / "phrases.txt")
    print(f"import_prompts: wrote {out}/system.txt, step.txt, phrases.txt")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
