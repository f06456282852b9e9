"""Make docs/images/sample.png, the README's picture: the sample's two drawings and its reconstruction.

python scripts/readme_picture.py
"""

from pathlib import Path

import cv2
import numpy as np

from ortho_widgets import reconstruct
from ortho_widgets.data import sample_document
from ortho_widgets.synth.render import shaded_view

OUT = Path(__file__).resolve().parents[1] / "docs" / "images" / "sample.png"


def main() -> None:
    doc = sample_document()
    result = reconstruct(doc)
    height = doc.views["front"].shape[0]
    three_d = shaded_view(list(result.parts.values()), size=(height, 420))
    picture = np.hstack([doc.views["front"].pixels, doc.views["side"].pixels, three_d])
    OUT.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(OUT), cv2.cvtColor(picture, cv2.COLOR_RGB2BGR))
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
