"""Preview3D: the parts' meshes in a pythreejs scene with orbit controls. Everything pythreejs-specific is here.

An update sends only what changed: a part whose mesh object is the same is skipped; a part whose topology (faces)
is unchanged gets its float32 positions reassigned and its normals recomputed in the browser
(``computeVertexNormals`` on the geometry), so its bytes on the wire are the positions and a few hundred bytes of
JSON; a new part, or one whose faces changed, gets a new geometry with float32 positions, uint32 indices and
float32 normals (``docs/design.md`` explains why new geometries carry their normals).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pythreejs as three
from ipywidgets import VBox
from traitlets import Bool, Enum, Unicode

from .theme import THEME, Theme

#: the camera's vertical field of view, degrees
FOV = 40.0


@dataclass
class _PartView:
    """The pythreejs objects of one part and what they show."""

    mesh: three.Mesh
    material: three.MeshPhongMaterial
    geometry: three.BufferGeometry
    position: three.BufferAttribute
    normal: three.BufferAttribute
    faces: np.ndarray  # (m, 3) uint32, what the index holds
    source: object  # the trimesh.Trimesh shown


class Preview3D(VBox):
    """A 3D view of a model's parts: one mesh per part in its own colour, the selected part highlighted.

    Parameters
    ----------
    model : an :class:`ortho_widgets.model.Model` to follow (its ``parts`` and ``selection``), or None to drive
        the preview with :meth:`show`
    state : the studio's :class:`~ortho_widgets.widgets.state.UIState`, for its ``selected_only`` option
    width, height : renderer size in pixels
    theme : the part colours and the highlight
    """

    #: (str) ``"smooth"`` (per-vertex normals) or ``"flat"`` (per-face) shading
    shading = Enum(("smooth", "flat"), default_value="smooth")
    #: (bool) draw the triangles' edges instead of their surface
    wireframe = Bool(False)
    #: (str or None) the highlighted part
    selected = Unicode(None, allow_none=True)
    #: (bool) show only the selected part (all parts when none is selected)
    selected_only = Bool(False)

    def __init__(
        self, model=None, *, state=None, width: int = 420, height: int = 420, theme: Theme = THEME, **kwargs
    ) -> None:
        self.theme = theme
        self._parts: dict[str, _PartView] = {}
        self._fitted = False
        self.camera = three.PerspectiveCamera(
            position=[0.0, 0.0, 4.0],
            fov=FOV,
            aspect=width / height,
            near=0.01,
            far=100.0,
            children=[three.DirectionalLight(position=[1.0, 2.0, 3.0], intensity=0.7)],
        )
        # the parts sit in a group moved so that their centre is the origin, where the orbit controls aim
        self.group = three.Group()
        self.scene = three.Scene(
            children=[self.camera, three.AmbientLight(intensity=0.45), self.group], background="#f6f8fa"
        )
        self.controls = three.OrbitControls(controlling=self.camera)
        self.renderer = three.Renderer(
            scene=self.scene, camera=self.camera, controls=[self.controls], width=width, height=height, antialias=True
        )
        super().__init__([self.renderer], **kwargs)
        self.add_class("ortho-preview")
        self.observe(self._restyle, names=["shading", "wireframe"])
        self.observe(self._highlight, names=["selected", "selected_only"])
        self.model = model
        if state is not None:
            self.selected_only = state.selected_only
            state.observe(lambda change: setattr(self, "selected_only", change["new"]), names="selected_only")
        if model is not None:
            self._views = tuple(model.document.views.values())
            model.observe(self._parts_changed, names="parts")
            model.observe(lambda change: setattr(self, "selected", change["new"]), names="selection")
            self.selected = model.selection
            self.show(model.parts)

    @property
    def meshes(self) -> dict:
        """Part name -> its ``pythreejs.Mesh`` (read it, do not edit it)."""
        return {name: view.mesh for name, view in self._parts.items()}

    def show(self, parts: dict) -> None:
        """Show ``parts`` (name -> ``trimesh.Trimesh``), sending only what changed since the last call.

        Colours follow the order of ``parts``; parts no longer present leave the scene. The browser renders
        once, after every changed part has its positions and normals.
        """
        names = list(parts)
        removed = [name for name in self._parts if name not in parts]
        if not removed and all(
            name in self._parts and self._parts[name].source is mesh for name, mesh in parts.items()
        ):
            return
        added = []
        with self.renderer.hold():
            for index, (name, mesh) in enumerate(parts.items()):
                view = self._parts.get(name)
                if view is not None and view.source is mesh:
                    continue
                vertices = np.ascontiguousarray(mesh.vertices, dtype=np.float32)
                faces = np.ascontiguousarray(mesh.faces, dtype=np.uint32)
                if view is None or not _same_topology(view, vertices, faces):
                    view = self._build(name, vertices, faces, mesh, index, view)
                    added.append(name)
                elif not np.array_equal(vertices, view.position.array):
                    self._move(view, vertices, mesh)
                view.source = mesh
            for name in removed:
                _close(self._parts.pop(name), everything=True)
            for index, name in enumerate(names):
                self._parts[name].material.color = self.theme.part_colour(index)
            if added or removed:
                self.group.children = [self._parts[n].mesh for n in names]
            self._highlight()
        if not self._fitted and parts:
            self.fit()

    def _parts_changed(self, change) -> None:
        """New meshes: shown; framed again when the views changed (a calibration, new drawings, a loaded file),
        as the character may now be elsewhere or another size."""
        views = tuple(self.model.document.views.values())
        if any(new is not old for new, old in zip(views, self._views, strict=True)):
            self._views, self._fitted = views, False
        self.show(change["new"])

    def fit(self) -> None:
        """Centre the parts on the origin and put the camera in front of them (on +Z, looking down -Z), far
        enough to see them whole. The orbit controls keep aiming at the origin, so this needs no camera turn."""
        if not self._parts:
            return
        boxes = np.array([view.source.bounds for view in self._parts.values()])
        low, high = boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)
        radius = max(float(np.linalg.norm(high - low)) / 2, 1e-3)
        distance = radius / np.sin(np.radians(FOV) / 2)
        self.group.position = tuple(float(-v) for v in (low + high) / 2)
        self.camera.position = (0.0, 0.0, distance)
        self.camera.near, self.camera.far = distance / 100, distance * 10
        self.controls.target = (0.0, 0.0, 0.0)
        self._fitted = True

    # -- internals ------------------------------------------------------------------------------------
    def _move(self, view: _PartView, vertices: np.ndarray, mesh) -> None:
        """Same faces: new positions only, and the browser recomputes the normals."""
        view.position.array = vertices
        view.geometry.exec_three_obj_method("computeVertexNormals")
        # the kernel-side copy follows without a message, so a reloaded page gets matching normals
        view.normal.array[:] = _normals(mesh)

    def _build(self, name: str, vertices, faces, mesh, index: int, old: _PartView | None) -> _PartView:
        position = three.BufferAttribute(vertices, normalized=False)
        normal = three.BufferAttribute(_normals(mesh), normalized=False)
        geometry = three.BufferGeometry(
            attributes={
                "position": position,
                "normal": normal,
                "index": three.BufferAttribute(faces.ravel(), normalized=False),
            }
        )
        if old is None:
            material = three.MeshPhongMaterial(
                color=self.theme.part_colour(index),
                shininess=20,
                flatShading=self.shading == "flat",
                wireframe=self.wireframe,
            )
            mesh_widget = three.Mesh(geometry, material, name=name)
        else:
            material, mesh_widget = old.material, old.mesh
            mesh_widget.geometry = geometry
            _close(old, everything=False)
        view = _PartView(mesh_widget, material, geometry, position, normal, faces, mesh)
        self._parts[name] = view
        return view

    def _restyle(self, change) -> None:
        for view in self._parts.values():
            view.material.wireframe = self.wireframe
            if view.material.flatShading != (self.shading == "flat"):
                view.material.flatShading = self.shading == "flat"
                view.material.needsUpdate = True

    def _highlight(self, change=None) -> None:
        only = self.selected_only and self.selected in self._parts
        for name, view in self._parts.items():
            view.material.emissive = self.theme.highlight if name == self.selected else "#000000"
            view.mesh.visible = not only or name == self.selected


def _close(view: _PartView, *, everything: bool) -> None:
    """Close the front-end models of a part's geometry (and of its mesh and material with ``everything``)."""
    widgets = [view.geometry, *view.geometry.attributes.values()]
    if everything:
        widgets += [view.mesh, view.material]
    for widget in widgets:
        widget.close()


def _same_topology(view: _PartView, vertices: np.ndarray, faces: np.ndarray) -> bool:
    return (
        len(vertices) == len(view.normal.array)
        and faces.shape == view.faces.shape
        and (faces is view.faces or np.array_equal(faces, view.faces))
    )


def _normals(mesh) -> np.ndarray:
    """(n, 3) float32 area-weighted vertex normals, as three.js's ``computeVertexNormals`` makes them."""
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    corners = vertices[faces]
    face_normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    normals = np.zeros_like(vertices)
    for k in range(3):
        np.add.at(normals, faces[:, k], face_normals)
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    return (normals / np.where(length > 0, length, 1.0)).astype(np.float32)
