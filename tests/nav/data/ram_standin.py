"""A stand-in with RAM++'s interface (recognize-anything ram/models/ram_plus.py: the attributes
generate_tag reads, and generate_tag itself), tiny and randomly initialised, so
scripts/export_ram.py and the TorchScript tagger are tested without the 3 GB checkpoint.
Our own code; the real model has a Swin-L encoder and a BERT tagging head."""
import numpy as np
import torch
import torch.nn.functional as F
from torch import nn


class TaggingHead(nn.Module):
    """Query2Label-style: label queries attend to the image tokens (BERT in the real model)."""

    def __init__(self, width, encoder_width=512):
        super().__init__()
        self.attn = nn.MultiheadAttention(width, 4, kdim=encoder_width, vdim=encoder_width, batch_first=True)
        self.out = nn.Linear(width, width)

    def forward(self, encoder_embeds, encoder_hidden_states, encoder_attention_mask, return_dict=False, mode="tagging"):
        x, _ = self.attn(encoder_embeds, encoder_hidden_states, encoder_hidden_states)
        return (torch.tanh(self.out(x)),)


class RAM_plus(nn.Module):
    def __init__(self, image_size=384, vit="swin_l", num_class=12, des_per_class=3, width=64):
        super().__init__()
        torch.manual_seed(0)
        self.num_class = num_class
        self.visual_encoder = nn.Sequential(nn.Conv2d(3, 96, 32, stride=32), nn.Flatten(2))
        self.cls = nn.Parameter(torch.randn(1, 96, 1))
        self.image_proj = nn.Linear(96, 512)
        self.label_embed = nn.Parameter(torch.randn(num_class * des_per_class, 512))
        self.reweight_scale = nn.Parameter(torch.ones([]) * np.log(1 / 0.07))
        self.wordvec_proj = nn.Linear(512, width)
        self.tagging_head = TaggingHead(width)
        self.fc = nn.Linear(width, 1)
        with torch.no_grad():
            self.fc.weight.mul_(8.0)  # scores that spread around the thresholds
        self.tag_list = np.array([f"thing{i}" for i in range(num_class)])
        self.class_threshold = torch.tensor([0.5, 0.45, 0.55, 0.4, 0.6, 0.5, 0.35, 0.65, 0.5, 0.48, 0.52, 0.5])
        self.delete_tag_index = [3]
        # The real visual encoder returns [B, 1 + N, C] tokens; this one too.
        self.visual_encoder = _Tokens(self.visual_encoder, self.cls)

    def generate_tag(self, image):
        image_embeds = self.image_proj(self.visual_encoder(image))
        image_atts = torch.ones(image_embeds.size()[:-1], dtype=torch.long)
        image_cls_embeds = image_embeds[:, 0, :]
        bs = image_embeds.shape[0]
        des_per_class = int(self.label_embed.shape[0] / self.num_class)
        image_cls_embeds = image_cls_embeds / image_cls_embeds.norm(dim=-1, keepdim=True)
        logits_per_image = self.reweight_scale.exp() * image_cls_embeds @ self.label_embed.t()
        weight_normalized = F.softmax(logits_per_image.view(bs, -1, des_per_class), dim=2)
        label_embed_reweight = torch.empty(bs, self.num_class, 512)
        for i in range(bs):
            reshaped_value = self.label_embed.view(-1, des_per_class, 512)
            label_embed_reweight[i] = (weight_normalized[i].unsqueeze(-1) * reshaped_value).sum(dim=1)
        label_embed = F.relu(self.wordvec_proj(label_embed_reweight))
        tagging_embed = self.tagging_head(encoder_embeds=label_embed, encoder_hidden_states=image_embeds,
                                          encoder_attention_mask=image_atts, return_dict=False, mode="tagging")
        logits = self.fc(tagging_embed[0]).squeeze(-1)
        targets = torch.where(torch.sigmoid(logits) > self.class_threshold, torch.tensor(1.0), torch.zeros(self.num_class))
        tag = targets.numpy()
        tag[:, self.delete_tag_index] = 0
        out = []
        for b in range(bs):
            index = np.argwhere(tag[b] == 1)
            out.append(" | ".join(self.tag_list[index].squeeze(axis=1)))
        return out, out


class _Tokens(nn.Module):
    def __init__(self, patchify, cls):
        super().__init__()
        self.patchify = patchify
        self.cls = cls

    def forward(self, image):
        tokens = self.patchify(image)  # [B, 96, N]
        tokens = torch.cat([self.cls.expand(tokens.shape[0], -1, -1), tokens], dim=2)
        return tokens.transpose(1, 2)  # [B, 1 + N, 96]


def ram_plus(pretrained="", **kwargs):
    return RAM_plus(**kwargs)
