# A stand-in shaped like SmartWay-Code's api.py (97af4df); never run, only parsed.
def gpt_infer_back_track(system, text, image_list, step=None, img_id=None):
    user_content = []
    if step == 0:
        for i, image in enumerate(image_list, start=1):
            user_content.append({"type": "text", "text": f"Image {i}:"})
    else:
        for i, image in enumerate(image_list):
            user_content.append({"type": "text", "text": f"Image {img_id[i]}:"})
    user_content.append({"type": "text", "text": text})
    return user_content
