"""Finding and loading a CLIP model: a local folder (checked file by file) or a hub id.

transformers 5's ``CLIPImageProcessor`` is the torchvision backend, and torchvision cannot run
next to this project's CPU torch; so the image processor is always the Pillow backend,
``CLIPImageProcessorPil``, which reads the same ``preprocessor_config.json`` and gives the
same pixels. transformers is imported here only, when a model is first needed.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from p2p_core.errors import ConfigError

# Each requirement is met by any one of its alternatives (sets of files that go together).
REQUIRED_FILES: dict[str, tuple[tuple[str, ...], ...]] = {
    "model config": (("config.json",),),
    # safetensors only: a pytorch_model.bin is a pickle, and loading one can run code
    "model weights": (("model.safetensors",), ("model.safetensors.index.json",)),
    "tokenizer": (("tokenizer.json",), ("vocab.json", "merges.txt")),
    "image processor config": (("preprocessor_config.json",), ("processor_config.json",)),
}


@dataclass(frozen=True)
class LoadedClip:
    model: Any  # transformers.CLIPModel, in eval mode
    tokenizer: Any
    image_processor: Any
    source: str


def missing_files(folder: Path) -> list[str]:
    """One line per unmet requirement of a model folder, naming the file(s) it needs."""
    missing = []
    for what, alternatives in REQUIRED_FILES.items():
        if not any(all((folder / name).is_file() for name in files) for files in alternatives):
            names = " or ".join(" + ".join(files) for files in alternatives)
            pickled = what == "model weights" and any(folder.glob("pytorch_model*.bin"))
            missing.append(f"{what} ({names}; pytorch_model.bin is a pickle and is not "
                           "loaded: save the model with safetensors)" if pickled
                           else f"{what} ({names})")
    return missing


def _looks_like_path(model: str) -> bool:
    return model.startswith(("/", "./", "../", "~")) or "\\" in model


def resolve(model: str) -> tuple[str, bool]:
    """(what to pass to from_pretrained, whether it is a local folder); checks folders."""
    path = Path(model).expanduser()
    if path.is_dir():
        missing = missing_files(path)
        if missing:
            raise ConfigError(
                f"ranker.params.model: CLIP model folder {path} is incomplete: missing "
                + "; ".join(missing)
            )
        return str(path), True
    if path.exists():
        raise ConfigError(f"ranker.params.model: {path} is a file, not a CLIP model folder")
    if _looks_like_path(model):
        raise ConfigError(f"ranker.params.model: CLIP model folder {path} does not exist")
    return model, False


def load_clip(model: str, *, local_files_only: bool) -> LoadedClip:
    """Load model, tokenizer and image processor; every failure is one ConfigError line."""
    source, local = resolve(model)
    from transformers import AutoTokenizer, CLIPImageProcessorPil, CLIPModel

    offline = local or local_files_only
    try:
        clip = CLIPModel.from_pretrained(source, local_files_only=offline,
                                         use_safetensors=True)
        tokenizer = AutoTokenizer.from_pretrained(source, local_files_only=offline)
        processor = CLIPImageProcessorPil.from_pretrained(source, local_files_only=offline)
    except (OSError, ValueError, KeyError) as exc:
        where = "folder" if local else "hub id"
        hint = "" if local or not local_files_only else (
            " (offline: it must already be in the Hugging Face cache; set "
            "ranker.params.local_files_only=false to download, or give a folder)"
        )
        first_line = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ConfigError(
            f"ranker.params.model: cannot load CLIP {where} {model!r}{hint}: {first_line}"
        ) from None
    clip.eval()  # type: ignore[no-untyped-call]
    return LoadedClip(model=clip, tokenizer=tokenizer, image_processor=processor, source=source)
