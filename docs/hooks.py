"""MkDocs hooks: pages generated from the project's own sources at build time.

- `<!-- rotorjax:schema -->` becomes the model-file reference, from `rotorjax.model.schema()`.
- `<!-- rotorjax:include PATH -->` becomes the text of PATH (relative to the repository root),
  with its links into `docs/` made relative to the docs.
- `ROTORJAX_DOCS_EXECUTE_ONLY=01_bearing.ipynb,...` executes only those notebooks (the others are
  rendered as stored, without outputs): the docs test builds the site this way, since executing
  all nine takes about 10 minutes on two cores. Unset, every notebook is executed.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
_INCLUDE = re.compile(r"<!-- rotorjax:include (\S+) -->")


def on_config(config):
    only = os.environ.get("ROTORJAX_DOCS_EXECUTE_ONLY")
    if only:
        keep = {name.strip() for name in only.split(",") if name.strip()}
        others = [f"notebooks/{p.name}" for p in sorted((ROOT / "notebooks").glob("*.ipynb"))]
        jupyter = config.plugins["mkdocs-jupyter"]
        jupyter.config["execute_ignore"] = [p for p in others if Path(p).name not in keep]
    return config


def on_page_markdown(markdown: str, page, config, files) -> str:
    if "<!-- rotorjax:schema -->" in markdown:
        from rotorjax.model._schema import markdown as schema_markdown

        markdown = markdown.replace("<!-- rotorjax:schema -->", schema_markdown())

    def include(m: re.Match) -> str:
        text = (ROOT / m.group(1)).read_text(encoding="utf-8")
        return text.replace("](../docs/", "](")  # links into docs/, seen from docs/

    return _INCLUDE.sub(include, markdown)
