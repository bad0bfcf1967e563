# A stand-in shaped like SmartWay-Code's one_stage_prompt_manager.py (97af4df): the same
# functions and string expressions, with placeholder words, so scripts/import_prompts.py is
# tested without the upstream repository. Never run; only parsed.
import math


class OneStagePromptManager(object):
    def __init__(self, envs):
        self.envs = envs
        self.history = ['']
        self.planning = [["STANDIN first planning."]]

    def get_action_concept_backtrack(self, rel_heading):
        deg = math.degrees(rel_heading)
        if 0 <= deg < 30 or deg >= 330:
            return 'w-forward'
        elif 30 <= deg < 90:
            return 'w-slight-left'
        elif 90 <= deg < 150:
            return 'w-sharp-left'
        elif 150 <= deg <= 210:
            return 'w-around'
        elif 210 < deg < 270:
            return 'w-sharp-right'
        elif 270 <= deg < 330:
            return 'w-slight-right'

    def make_action_prompt_backtrackv2(self, candidate_angles, res_list, t=0):
        action_prompts = []
        for j, node_index in enumerate(candidate_angles):
            direction = self.get_action_concept_backtrack(0.0)
            if j == len(candidate_angles) - 1 and t != 0:
                action_text = f"STANDIN back option"
            else:
                action_text = direction + f" STANDIN to {node_index} (Image {node_index}) with {res_list[j]}."
            action_prompts.append(action_text)
        return action_prompts

    def make_action_options_backtrack(self, cand_inputs, t, res_list):
        action_prompts = cand_inputs["action_prompts"][0]
        if t >= 2:
            action_prompts = ['STANDIN-stop'] + action_prompts
        return action_prompts

    def make_history(self, a_t, nav_input, t):
        last_action = nav_input["only_actions"][0][a_t[0]]
        if t == 0:
            self.history[0] += f"""step {str(t)}: {last_action}"""
        else:
            self.history[0] += f""", step {str(t)}: {last_action}"""

    def make_r2r_json_prompts(self, instruction, cand_inputs, t, res_list):
        background = """STANDIN role."""
        background_supp = """STANDIN places with IDs.""" \
                        + """ STANDIN images each step."""
        instr_des = """STANDIN instruction block."""
        history = """STANDIN history block.  
        **STANDIN proof** line two."""
        option = """STANDIN options block with 'quotes'."""
        pre_planning = """STANDIN planning block."""
        requirement = """STANDIN questions:  
        1. one  
        2. two"""
        return_policy = """STANDIN return policy.  
        """
        thought = """STANDIN output: `"Action": "A"`."""
        task_description = f"""{background} {background_supp}\n{instr_des}\n{history}\n{pre_planning}\n{option}\n{return_policy}\n{requirement}\n{thought}"""
        init_history = 'STANDIN no history.'
        action_options_batch = [[]]
        i = 0
        if t == 0:
            prompt = f"""Instruction: {instruction}\nHistory: {init_history}\nPrevious Planning:\n{self.planning[i][-1]}\nAction options (step {str(t)}): {action_options_batch[i]}"""
        else:
            prompt = f"""Instruction: {instruction}\nHistory: {self.history[i]}\nPrevious Planning:\n{self.planning[i][-1]}\nAction options (step {str(t)}): {action_options_batch[i]}"""
        return task_description, prompt

    def parse_json_planning(self, json_output):
        try:
            planning = json_output["New Planning"]
        except:
            planning = "STANDIN no plan."
        self.planning[0].append(planning)
        return planning
