"""A transcription of SmartWay-Code's (97af4df) option, stop, history and index rules, written from
vlnce_baselines/GPT/one_stage_prompt_manager.py's algorithm (make_action_prompt_backtrackv2,
make_action_options_backtrack, make_r2r_json_prompts, parse_json_action, parse_json_planning,
make_history) and Policy_ViewSelection_VLNBERT.py's candidate order and angles, with the words of
a template folder. Our own code, for the C++ test nav/smartway_prompt_test.cpp.

    python3 smartway_options_reference.py IN.json OUT.json
IN: {"prompts": DIR, "episodes": [{"instruction", "backtrack": bool,
     "steps": [{"candidates": [{"row", "col", "tags"}], "reply": text}]}]}
OUT: one record per step: options, text, image_places, kind, candidate, history, planning, index0
"""
import json
import math
import re
import sys

import numpy as np


def load(folder):
    def read(name):
        text = open(f"{folder}/{name}", encoding="utf-8").read()
        return text[:-1] if text.endswith("\n") else text
    phrases = {}
    for line in read("phrases.txt").split("\n"):
        if line and not line.startswith("#"):
            key, value = line.split(": ", 1)
            phrases[key] = value
    return read("system.txt"), read("step.txt"), phrases


def fill(template, **values):
    return re.sub(r"\{\{(\w+)\}\}", lambda m: str(values[m.group(1)]), template)


def ccw_degrees(row):
    # Policy: 2*math.pi - angle_idxes.float()/120*2*math.pi in float32; math.degrees in double.
    a = np.float32(row) / np.float32(120) * np.float32(2) * np.float32(math.pi)
    return math.degrees(float(np.float32(2 * math.pi) - a))


def concept(deg, p):
    if 0 <= deg < 30 or deg >= 330:
        return p["forward"]
    if 30 <= deg < 90:
        return p["slight_left"]
    if 90 <= deg < 150:
        return p["sharp_left"]
    if 150 <= deg <= 210:
        return p["around"]
    if 210 < deg < 270:
        return p["sharp_right"]
    return p["slight_right"]


def run_episode(episode, step_template, p):
    history, planning, nodes = "", [p["first_planning"]], 0
    backtrack_flag, last_distance = False, 0
    out = []
    for t, step in enumerate(episode["steps"]):
        given = step["candidates"]
        order = sorted(range(len(given)), key=lambda i: (given[i]["row"], given[i]["col"]))  # nonzero()
        last_backtrack, backtrack_flag = backtrack_flag, False
        cands = [{"input": i, "angle": ccw_degrees(given[i]["row"]), "distance": (given[i]["col"] + 1) * 0.25,
                  "tags": " | ".join(given[i]["tags"])} for i in order]
        pseudo = episode["backtrack"] and not last_backtrack and last_distance != 0
        if pseudo:
            cands.append({"input": None, "angle": 180.0, "distance": last_distance, "tags": ""})
        nodes += 1  # the viewpoint
        prompts, places = [], []
        for j, c in enumerate(cands):
            place = nodes
            nodes += 1
            if pseudo and j == len(cands) - 1 and t != 0:
                prompts.append(p["backtrack"])
            else:
                prompts.append(fill(p["option"], direction=concept(c["angle"], p), place=place, tags=c["tags"]))
                places.append(place)
        options = ([p["stop"]] if t >= 2 else []) + prompts
        full = [chr(j + 65) + ". " + options[j] for j in range(len(options))]
        letters = [chr(j + 65) for j in range(len(options))]
        text = fill(step_template, instruction=episode["instruction"],
                    history=p["first_history"] if t == 0 else history, planning=planning[-1], step=t,
                    options=repr(full))
        index, index0 = 0, True
        try:
            reply = json.loads(step["reply"])
        except ValueError:
            reply = None
        try:
            action = str(reply["Action"])
            if action in letters:
                index, index0 = letters.index(action), False
        except (TypeError, KeyError):
            pass
        try:
            plan = reply["New Planning"]
        except (TypeError, KeyError):
            plan = p["no_plan"]
        planning.append(plan)
        if t >= 2:
            index -= 1
        record = {"options": full, "text": text, "image_places": places, "history": history,
                  "planning": str(planning[-1]), "index0": index0}  # as PM's f-string prints it
        if index == -1:
            record.update(kind="stop", candidate=-1)
            out.append(record)
            break
        chosen = cands[index]
        entry = prompts[index]
        history += ("" if t == 0 else ", ") + fill(p["history_step"], step=t, action=entry)
        backtrack_flag = entry == p["backtrack"] and chosen["input"] is None
        last_distance = chosen["distance"]
        record.update(kind="reverse" if chosen["input"] is None else "move",
                      candidate=-1 if chosen["input"] is None else chosen["input"], history=history)
        out.append(record)
    return out


def main():
    data = json.load(open(sys.argv[1]))
    _, step_template, phrases = load(data["prompts"])
    out = []
    for episode in data["episodes"]:
        out += run_episode(episode, step_template, phrases)
    json.dump(out, open(sys.argv[2], "w"))


if __name__ == "__main__":
    main()
