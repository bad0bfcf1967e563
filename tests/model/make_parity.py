"""Python references for the C++ model parity tests (tests/model/*_test.cpp).

    /usr/bin/python3 tests/model/make_parity.py COMPONENT OUTDIR

writes OUTDIR/COMPONENT_weights.pt ({name: tensor}, the layout scripts/export_weights.py
produces) and OUTDIR/COMPONENT_io.pt ({"input*": ..., "output": ...}), random weights and inputs
from a fixed seed, every module in eval mode. The references follow the public code's module
structure and parameter names (torchvision, the DINOv2 hub, habitat-baselines' DD-PPO ResNet,
WZ's BinaryDistPredictor_TRM with pytorch_transformers' BERT names, SmartWay's
ID_CrossAttention); they are written here, independently of the C++.
"""
import math
import sys

import torch
import torch.nn as nn
import torch.nn.functional as F

torch.manual_seed(0)


def randomise(module):
    """Non-trivial values for every parameter and buffer (BN statistics, LayerScale...)."""
    with torch.no_grad():
        for name, p in module.named_parameters():
            if p.dim() > 1:
                nn.init.normal_(p, std=1.0 / math.sqrt(p[0].numel()))
            else:
                p.uniform_(0.5, 1.5) if name.endswith("weight") or name.endswith("gamma") else p.uniform_(-0.1, 0.1)
        for name, b in module.named_buffers():
            if name.endswith("running_mean"):
                b.uniform_(-0.1, 0.1)
            elif name.endswith("running_var"):
                b.uniform_(0.5, 1.5)
    return module


# ---- DINOv2 (hub structure) -----------------------------------------------------------------

class Attention(nn.Module):
    def __init__(self, dim, heads):
        super().__init__()
        self.heads = heads
        self.qkv = nn.Linear(dim, dim * 3)
        self.proj = nn.Linear(dim, dim)

    def forward(self, x):
        b, n, c = x.shape
        qkv = self.qkv(x).reshape(b, n, 3, self.heads, c // self.heads).permute(2, 0, 3, 1, 4)
        q, k, v = qkv[0] * (c // self.heads) ** -0.5, qkv[1], qkv[2]
        attn = (q @ k.transpose(-2, -1)).softmax(dim=-1)
        return self.proj((attn @ v).transpose(1, 2).reshape(b, n, c))


class LayerScale(nn.Module):
    def __init__(self, dim):
        super().__init__()
        self.gamma = nn.Parameter(torch.ones(dim))

    def forward(self, x):
        return x * self.gamma


class Mlp(nn.Module):
    def __init__(self, dim, hidden):
        super().__init__()
        self.fc1, self.act, self.fc2 = nn.Linear(dim, hidden), nn.GELU(), nn.Linear(hidden, dim)

    def forward(self, x):
        return self.fc2(self.act(self.fc1(x)))


class Block(nn.Module):
    def __init__(self, dim, heads):
        super().__init__()
        self.norm1, self.attn, self.ls1 = nn.LayerNorm(dim, eps=1e-6), Attention(dim, heads), LayerScale(dim)
        self.norm2, self.mlp, self.ls2 = nn.LayerNorm(dim, eps=1e-6), Mlp(dim, 4 * dim), LayerScale(dim)

    def forward(self, x):
        x = x + self.ls1(self.attn(self.norm1(x)))
        return x + self.ls2(self.mlp(self.norm2(x)))


class PatchEmbed(nn.Module):
    def __init__(self, dim):
        super().__init__()
        self.proj = nn.Conv2d(3, dim, 14, 14)

    def forward(self, x):
        return self.proj(x).flatten(2).transpose(1, 2)


class DinoVit(nn.Module):
    def __init__(self, registers, dim=384, depth=12, heads=6, grid=37):
        super().__init__()
        self.patch_embed = PatchEmbed(dim)
        self.cls_token = nn.Parameter(torch.zeros(1, 1, dim))
        self.pos_embed = nn.Parameter(torch.zeros(1, 1 + grid * grid, dim))
        self.register_tokens = nn.Parameter(torch.zeros(1, registers, dim)) if registers else None
        self.mask_token = nn.Parameter(torch.zeros(1, dim))
        self.blocks = nn.ModuleList([Block(dim, heads) for _ in range(depth)])
        self.norm = nn.LayerNorm(dim, eps=1e-6)
        self.grid = grid
        # The hub: vits14 uses offset 0.1 and no antialias, vits14_reg offset 0 and antialias.
        self.offset, self.antialias = (0.0, True) if registers else (0.1, False)

    def interpolate_pos_encoding(self, h, w):
        m, dim = self.grid, self.pos_embed.shape[-1]
        patch = self.pos_embed[:, 1:].float().reshape(1, m, m, dim).permute(0, 3, 1, 2)
        kwargs = {}
        if self.offset:
            kwargs["scale_factor"] = ((h + self.offset) / m, (w + self.offset) / m)
        else:
            kwargs["size"] = (h, w)
        patch = F.interpolate(patch, mode="bicubic", antialias=self.antialias, **kwargs)
        patch = patch.permute(0, 2, 3, 1).reshape(1, -1, dim).to(self.pos_embed.dtype)
        return torch.cat((self.pos_embed[:, :1], patch), dim=1)

    def forward(self, x):
        b, _, hh, ww = x.shape
        t = torch.cat((self.cls_token.expand(b, -1, -1), self.patch_embed(x)), dim=1)
        t = t + self.interpolate_pos_encoding(hh // 14, ww // 14)
        if self.register_tokens is not None:
            t = torch.cat((t[:, :1], self.register_tokens.expand(b, -1, -1), t[:, 1:]), dim=1)
        for blk in self.blocks:
            t = blk(t)
        return self.norm(t)[:, 0]


# ---- DD-PPO ResNet (habitat-baselines structure) --------------------------------------------

class GnBottleneck(nn.Module):
    def __init__(self, inplanes, planes, groups, stride=1, downsample=None):
        super().__init__()
        self.convs = nn.Sequential(
            nn.Conv2d(inplanes, planes, 1, bias=False), nn.GroupNorm(groups, planes), nn.ReLU(True),
            nn.Conv2d(planes, planes, 3, stride=stride, padding=1, bias=False), nn.GroupNorm(groups, planes), nn.ReLU(True),
            nn.Conv2d(planes, planes * 4, 1, bias=False), nn.GroupNorm(groups, planes * 4))
        self.downsample = downsample
        self.relu = nn.ReLU(True)

    def forward(self, x):
        identity = x if self.downsample is None else self.downsample(x)
        return self.relu(self.convs(x) + identity)


class GnResNet(nn.Module):
    def __init__(self, base=32, groups=16, layers=(3, 4, 6, 3)):
        super().__init__()
        self.conv1 = nn.Sequential(nn.Conv2d(1, base, 7, stride=2, padding=3, bias=False), nn.GroupNorm(groups, base), nn.ReLU(True))
        self.maxpool = nn.MaxPool2d(3, stride=2, padding=1)
        self.inplanes = base
        self.layer1 = self._layer(base, groups, layers[0])
        self.layer2 = self._layer(base * 2, groups, layers[1], 2)
        self.layer3 = self._layer(base * 4, groups, layers[2], 2)
        self.layer4 = self._layer(base * 8, groups, layers[3], 2)

    def _layer(self, planes, groups, blocks, stride=1):
        down = None
        if stride != 1 or self.inplanes != planes * 4:
            down = nn.Sequential(nn.Conv2d(self.inplanes, planes * 4, 1, stride=stride, bias=False), nn.GroupNorm(groups, planes * 4))
        mods = [GnBottleneck(self.inplanes, planes, groups, stride, down)]
        self.inplanes = planes * 4
        mods += [GnBottleneck(self.inplanes, planes, groups) for _ in range(1, blocks)]
        return nn.Sequential(*mods)

    def forward(self, x):
        x = self.maxpool(self.conv1(x))
        return self.layer4(self.layer3(self.layer2(self.layer1(x))))


class DdppoEncoder(nn.Module):
    def __init__(self):
        super().__init__()
        self.backbone = GnResNet()
        self.compression = nn.Sequential(nn.Conv2d(1024, 128, 3, padding=1, bias=False), nn.GroupNorm(1, 128), nn.ReLU(True))

    def forward(self, depth):
        return self.compression(self.backbone(F.avg_pool2d(depth, 2)))


# ---- Predictor (WZ BinaryDistPredictor_TRM, BERT names) -------------------------------------

class BertLayerNorm(nn.Module):
    def __init__(self, hidden, eps=1e-12):
        super().__init__()
        self.weight, self.bias, self.eps = nn.Parameter(torch.ones(hidden)), nn.Parameter(torch.zeros(hidden)), eps

    def forward(self, x):
        u = x.mean(-1, keepdim=True)
        s = (x - u).pow(2).mean(-1, keepdim=True)
        return self.weight * (x - u) / torch.sqrt(s + self.eps) + self.bias


class Named(nn.Module):
    def __init__(this, /, **children):  # a child may be called "self" (BERT's attention.self)
        super().__init__()
        for k, v in children.items():
            this.add_module(k, v)


class BertLayer(nn.Module):
    def __init__(self, h, heads, ffn):
        super().__init__()
        self.heads = heads
        self.attention = Named(self=Named(query=nn.Linear(h, h), key=nn.Linear(h, h), value=nn.Linear(h, h)),
                               output=Named(dense=nn.Linear(h, h), LayerNorm=BertLayerNorm(h)))
        self.intermediate = Named(dense=nn.Linear(h, ffn))
        self.output = Named(dense=nn.Linear(ffn, h), LayerNorm=BertLayerNorm(h))

    def forward(self, x, mask):
        b, t, h = x.shape
        s = self.attention.self
        split = lambda y: y.view(b, t, self.heads, h // self.heads).permute(0, 2, 1, 3)
        scores = split(s.query(x)) @ split(s.key(x)).transpose(-1, -2) / math.sqrt(h // self.heads) + mask
        ctx = (scores.softmax(-1) @ split(s.value(x))).permute(0, 2, 1, 3).reshape(b, t, h)
        att = self.attention.output.LayerNorm(self.attention.output.dense(ctx) + x)
        gelu = lambda y: y * 0.5 * (1.0 + torch.erf(y / math.sqrt(2.0)))
        return self.output.LayerNorm(self.output.dense(gelu(self.intermediate.dense(att))) + att)


class IdCrossAttention(nn.Module):
    """SmartWay's ID_CrossAttention."""

    def __init__(self, img_dim, h, heads):
        super().__init__()
        self.query_linear, self.key_linear, self.value_linear = nn.Linear(img_dim, h), nn.Linear(h, h), nn.Linear(h, h)
        self.multihead_attn = nn.MultiheadAttention(h, heads)
        self.dropout1, self.norm1 = nn.Dropout(0.1), nn.LayerNorm(h)
        self.ffn = nn.Sequential(nn.Linear(h, 4 * h), nn.ReLU(), nn.Linear(4 * h, h))
        self.dropout2, self.norm2 = nn.Dropout(0.1), nn.LayerNorm(h)

    def forward(self, img, depth, views):
        allowed = torch.zeros(views, views)
        for i in range(views):
            allowed[i, (i - 1) % views] = allowed[i, i] = allowed[i, (i + 1) % views] = 1
        q = self.query_linear(img).permute(1, 0, 2)
        k = self.key_linear(depth).permute(1, 0, 2)
        v = self.value_linear(depth).permute(1, 0, 2)
        out, _ = self.multihead_attn(q, k, v, attn_mask=~allowed.bool())
        out = self.norm1(self.dropout1(out.permute(1, 0, 2)) + depth)
        return self.norm2(self.dropout2(self.ffn(out)) + out)


class Predictor(nn.Module):
    def __init__(self, fusion, rgb_dim, depth_dim=2048, h=768, heads=12, ffn=3072, layers=2, smartway_extras=False):
        super().__init__()
        self.fusion = fusion
        if fusion == "cwp":
            self.visual_fc_rgb = nn.Sequential(nn.Flatten(), nn.Linear(rgb_dim, h), nn.ReLU(True))
        self.visual_fc_depth = nn.Sequential(nn.Flatten(), nn.Linear(depth_dim, h), nn.ReLU(True))
        if fusion == "cwp":
            self.visual_merge = nn.Sequential(nn.Linear(2 * h, h), nn.ReLU(True))
        if fusion == "cross_attention":
            self.pre_fuse = IdCrossAttention(rgb_dim, h, heads)
        if smartway_extras:  # in the SmartWay checkpoint, never used by its forward
            self.visual_fc_rgb = nn.Sequential(nn.Linear(rgb_dim, h), nn.ReLU(True))
            self.visual_merge = nn.Sequential(nn.Linear(2 * h, h), nn.ReLU(True))
            self.attn = nn.MultiheadAttention(h, heads, batch_first=True)
            self.ffn = nn.Sequential(nn.Linear(h, ffn), nn.ReLU(), nn.Dropout(0.1), nn.Linear(ffn, h))
        self.waypoint_TRM = Named(bert=Named(encoder=Named(layer=nn.ModuleList([BertLayer(h, heads, ffn) for _ in range(layers)]))))
        self.vis_classifier = nn.Sequential(nn.Linear(h, h), nn.ReLU(), nn.Linear(h, 120))
        allowed = torch.zeros(12, 12)
        for r in range(12):
            for d in (-1, 0, 1):
                allowed[r, (r + d) % 12] = 1
        self.register_buffer("mask", ((1.0 - allowed) * -10000.0).view(1, 1, 12, 12), persistent=False)

    def forward(self, rgb, depth):
        b = depth.shape[0] // 12
        depth_x = self.visual_fc_depth(depth).reshape(b, 12, -1)
        if self.fusion == "cwp":
            x = self.visual_merge(torch.cat((self.visual_fc_rgb(rgb).reshape(b, 12, -1), depth_x), -1))
        elif self.fusion == "cross_attention":
            x = self.pre_fuse(rgb.reshape(b, 12, -1), depth_x, 12)
        else:
            x = depth_x
        for layer in self.waypoint_TRM.bert.encoder.layer:
            x = layer(x, self.mask)
        logits = self.vis_classifier(x).reshape(b, 120, 12)
        return torch.cat((logits[:, 5:], logits[:, :5]), dim=1)


def save(outdir, name, model, io):
    sd = {k: v.contiguous() for k, v in model.state_dict().items()}
    torch.save(sd, f"{outdir}/{name}_weights.pt")
    torch.save(io, f"{outdir}/{name}_io.pt")


def main():
    component, outdir = sys.argv[1], sys.argv[2]
    with torch.no_grad():
        if component == "resnet50":
            import torchvision
            m = randomise(torchvision.models.resnet50()).eval()
            x = torch.randn(2, 3, 224, 224)
            trunk = nn.Sequential(*list(m.children())[:-2])
            save(outdir, component, m, {"input": x, "output": trunk(x), "logits": m(x)})
        elif component in ("dinov2_vits14", "dinov2_vits14_reg"):
            m = randomise(DinoVit(registers=4 if component.endswith("reg") else 0)).eval()
            x = torch.randn(2, 3, 224, 224)
            save(outdir, component, m, {"input": x, "output": m(x)})
        elif component == "ddppo":
            m = randomise(DdppoEncoder()).eval()
            x = torch.rand(2, 1, 256, 256)
            sd = {"actor_critic.net.visual_encoder." + k: v for k, v in m.state_dict().items()}
            torch.save({"state_dict": sd, "config": "stand-in for the habitat config"}, f"{outdir}/ddppo_checkpoint.pth")
            torch.save({"input": x, "output": m(x)}, f"{outdir}/ddppo_io.pt")
        elif component in ("cwp", "cross_attention", "depth_only"):
            rgb_dim = {"cwp": 2048 * 7 * 7 // 64, "cross_attention": 384, "depth_only": 1}[component]
            h, heads, ffn = (96, 12, 384)  # small but the real head count; the C++ test uses the same sizes
            m = randomise(Predictor(component, rgb_dim, h=h, heads=heads, ffn=ffn,
                                    smartway_extras=component == "cross_attention")).eval()
            rgb = torch.randn(2 * 12, 32, 7, 7) if component == "cwp" else torch.randn(2 * 12, rgb_dim)
            depth = torch.randn(2 * 12, 128, 4, 4)
            out = m(rgb, depth)
            if component == "cwp":  # a WZ/DC-layout checkpoint, to go through export_weights.py
                torch.save({"predictor": {"state_dict": {"module." + k: v for k, v in m.state_dict().items()}}},
                           f"{outdir}/cwp_checkpoint.pth")
            save(outdir, component, m, {"input_rgb": rgb, "input_depth": depth, "output": out})
        elif component == "int8_linear":
            # torch.ao's dynamic int8 Linear (per-channel weights, oneDNN): what Int8Linear matches.
            torch.backends.quantized.engine = "onednn"
            m = randomise(nn.Sequential(nn.Linear(384, 1536))).eval()
            q = torch.ao.quantization.quantize_dynamic(
                m, {nn.Linear: torch.ao.quantization.per_channel_dynamic_qconfig}, dtype=torch.qint8)
            x = torch.randn(3, 50, 384)
            save(outdir, component, m, {"input": x, "output": q(x), "float": m(x)})
        else:
            sys.exit(f"unknown component {component}")


if __name__ == "__main__":
    main()
