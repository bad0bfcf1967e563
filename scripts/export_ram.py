#!/usr/bin/env python3
"""Exports a recognize-anything RAM++ model into the TorchScript tagger format of nav/tagger.h.

    python3 scripts/export_ram.py --checkpoint ram_plus_swin_large_14m.pth --out checkpoints/ram_plus
    # writes checkpoints/ram_plus.pt, ram_plus_tags.txt, ram_plus_thresholds.txt, ram_plus_delete.txt
    navigator: {tagger: {type: torchscript, model: checkpoints/ram_plus.pt, labels: checkpoints/ram_plus_tags.txt,
                         thresholds: checkpoints/ram_plus_thresholds.txt, delete: checkpoints/ram_plus_delete.txt,
                         order: label_list, max_tags: 0, input_px: 384}}

Needs a machine with the recognize-anything package (`ram`) and its checkpoint; this project's
machines have neither, so `--module FILE.py` loads a stand-in instead (the test does). The traced
module maps an ImageNet-normalised [1, 3, 384, 384] image to RAM++'s [1, L] logits: the tensor part
of ram_plus.py's generate_tag (image_proj(visual_encoder), the reweighted label embeddings,
tagging_head, fc). The tag list, the per-class thresholds (class_threshold) and the deleted tags
(delete_tag_index) go beside it, so the C++ tagger applies generate_tag's rule: sigmoid strictly
above the class threshold, deleted tags dropped, tag-list order, joined " | " by the prompt.
Exit 2 for bad input.
"""
import argparse
import importlib.util
import sys
from pathlib import Path

import torch
import torch.nn.functional as F


class RamPlusLogits(torch.nn.Module):
    """generate_tag up to its logits, batched (the upstream loop over the batch, vectorised)."""

    def __init__(self, ram):
        super().__init__()
        self.visual_encoder = ram.visual_encoder
        self.image_proj = ram.image_proj
        self.wordvec_proj = ram.wordvec_proj
        self.tagging_head = ram.tagging_head
        self.fc = ram.fc
        self.register_buffer("label_embed", ram.label_embed.detach().clone())
        self.register_buffer("reweight_scale", ram.reweight_scale.detach().clone())
        self.num_class = int(ram.num_class)

    def forward(self, image):
        image_embeds = self.image_proj(self.visual_encoder(image))
        image_atts = torch.ones(image_embeds.size()[:-1], dtype=torch.long, device=image.device)
        image_cls_embeds = image_embeds[:, 0, :]
        bs = image_embeds.shape[0]
        des_per_class = int(self.label_embed.shape[0] / self.num_class)
        image_cls_embeds = image_cls_embeds / image_cls_embeds.norm(dim=-1, keepdim=True)
        logits_per_image = self.reweight_scale.exp() * image_cls_embeds @ self.label_embed.t()
        weight_normalized = F.softmax(logits_per_image.view(bs, -1, des_per_class), dim=2)
        reshaped_value = self.label_embed.view(-1, des_per_class, self.label_embed.shape[1])
        label_embed_reweight = (weight_normalized.unsqueeze(-1) * reshaped_value.unsqueeze(0)).sum(dim=2)
        label_embed = F.relu(self.wordvec_proj(label_embed_reweight))
        tagging_embed = self.tagging_head(encoder_embeds=label_embed, encoder_hidden_states=image_embeds,
                                          encoder_attention_mask=image_atts, return_dict=False, mode="tagging")
        return self.fc(tagging_embed[0]).squeeze(-1)


def load_ram(args):
    if args.module:
        spec = importlib.util.spec_from_file_location("ram_standin", args.module)
        if spec is None or not Path(args.module).is_file():
            raise FileNotFoundError(f"--module {args.module} not found")
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        return mod.ram_plus(pretrained=args.checkpoint or "", image_size=args.image_size, vit="swin_l")
    try:
        from ram.models import ram_plus  # recognize-anything
    except ImportError as e:
        raise FileNotFoundError("the recognize-anything package (`ram`) is not importable; install it or pass --module") from e
    if not Path(args.checkpoint).is_file():
        raise FileNotFoundError(f"--checkpoint {args.checkpoint} not found")
    return ram_plus(pretrained=args.checkpoint, image_size=args.image_size, vit="swin_l")


def main(argv):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--checkpoint", default="", help="ram_plus_swin_large_14m.pth")
    p.add_argument("--module", default="", help="a Python file defining ram_plus(...) (a stand-in; tests)")
    p.add_argument("--image-size", type=int, default=384)
    p.add_argument("--out", required=True, help="output prefix: PREFIX.pt, PREFIX_tags.txt, ...")
    args = p.parse_args(argv[1:])
    try:
        ram = load_ram(args)
    except (FileNotFoundError, OSError) as e:
        print(f"export_ram: {e}", file=sys.stderr)
        return 2
    ram.eval()
    wrapper = RamPlusLogits(ram).eval()
    example = torch.zeros(1, 3, args.image_size, args.image_size)
    with torch.no_grad():
        traced = torch.jit.trace(wrapper, example, check_trace=False)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tags = [str(t) for t in ram.tag_list]
    if any(not t or "\n" in t for t in tags):
        print("export_ram: an empty or multi-line tag cannot go into the one-per-line list", file=sys.stderr)
        return 2
    files = {
        "_tags.txt": "\n".join(tags) + "\n",
        "_thresholds.txt": "\n".join(repr(float(x)) for x in ram.class_threshold.tolist()) + "\n",
        "_delete.txt": "".join(tags[i] + "\n" for i in sorted(set(int(i) for i in ram.delete_tag_index))),
    }
    for suffix, text in files.items():
        tmp = Path(str(out) + suffix + ".tmp")
        tmp.write_text(text, encoding="utf-8")
        tmp.replace(str(out) + suffix)
    tmp = Path(str(out) + ".pt.tmp")
    traced.save(str(tmp))
    tmp.replace(str(out) + ".pt")
    print(f"export_ram: wrote {out}.pt and its tag, threshold and delete lists ({len(tags)} tags)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
