//! The GUI's `geometry_dict` built into the wall mesh, as MFiX's GUI builds `geometry.stl`
//! before the solver runs: every top-level item of the tree (implicit shapes only through a
//! `sample_implicit` filter, as the GUI exports them) appended into one mesh.
//!
//! Built: STL files (with the GUI's `flipnormals`, `scale`, `rotation*`, `translation*`
//! about the file's vertex centroid, or about the origin with `aboutorigin`); implicit
//! sphere, box, cylinder, cone and quadric shapes (`center*`, `rotation*`, `radius`,
//! `height`, `lengthx/y/z`, `a0` … `a9`) combined by `boolean_implicit` union, intersection
//! and difference, sampled by a `sample_implicit` filter (`samplesx/y/z`, `minx` … `maxz`;
//! the GUI's defaults 40 and the child's bounds); the `transform`, `flip_normals`,
//! `reverse_sense`, `clean` and `triangle` filters. Values may be GUI equations of the
//! project's `parameters`. Refused by name: primitive, procedural and parametric shapes,
//! booleans of triangle meshes and the other filters (smoothing, decimation, subdivision).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use polydem_core::MeshData;
use serde_json::Value as Json;

use super::{expand, expr, gui_err, json};
use crate::DeckError;
use crate::mesh::implicit::Implicit;
use crate::mesh::isosurface::{Grid, zero_surface};
use crate::mesh::{self, Placement};
use crate::parse::Deck;

/// What the GUI's geometry is.
#[derive(Debug, Clone)]
pub enum GuiGeometry {
    /// One STL file, used as it is.
    File(PathBuf),
    /// A mesh built from the GUI's items.
    Built {
        /// The mesh (facets of zero area not yet dropped).
        mesh: MeshData,
        /// What was built, for the log.
        what: String,
    },
}

/// The GUI's geometry of `deck` (folder `dir`); `None` when the section has none.
///
/// # Errors
/// [`DeckError::Gui`] naming the item that cannot be built, [`DeckError::Geometry`] for an
/// STL that cannot be read.
pub fn geometry(deck: &Deck, dir: &Path) -> Result<Option<GuiGeometry>, DeckError> {
    let Some(g) = json(deck, "geometry")? else {
        return Ok(None);
    };
    let Some(dict) = g.get("geometry_dict").and_then(Json::as_object) else {
        return Ok(None);
    };
    if dict.is_empty() {
        return Ok(None);
    }
    let mut tree: BTreeMap<String, Vec<String>> = BTreeMap::new();
    if let Some(t) = g.get("tree").and_then(Json::as_object) {
        for (k, v) in t {
            let kids = v
                .as_array()
                .map(|a| {
                    a.iter()
                        .filter_map(|c| c.as_str().map(str::to_owned))
                        .collect()
                })
                .unwrap_or_default();
            tree.insert(k.clone(), kids);
        }
    }
    let cx = Builder {
        deck,
        dir,
        dict,
        tree: &tree,
        params: parameters(deck)?,
    };
    let children: BTreeSet<String> = dict.keys().flat_map(|k| cx.children(k)).collect();
    let top: Vec<&String> = dict
        .keys()
        .filter(|k| !children.contains(k.as_str()))
        .filter(|k| !cx.geo_type(k).contains("implicit"))
        .collect();
    if top.is_empty() {
        return Err(gui_err(
            deck,
            "geometry",
            "geometry_dict has no item the GUI exports (implicit shapes need a sample_implicit filter)".into(),
        ));
    }
    // One STL used as it is: its file (as MFiX's GUI would copy it).
    if let [name] = top[..]
        && cx.geo_type(name) == "stl"
        && !cx.stl_moves(name)?
    {
        return Ok(Some(GuiGeometry::File(cx.stl_path(name)?)));
    }
    let mut out = MeshData {
        vertices: Vec::new(),
        triangles: Vec::new(),
    };
    let mut what = Vec::new();
    for name in top {
        let (m, w) = cx.mesh(name, 0)?;
        mesh::append(&mut out, &m);
        what.push(w);
    }
    Ok(Some(GuiGeometry::Built {
        mesh: out,
        what: what.join(" + "),
    }))
}

/// The project's parameters (`#!MFIX-GUI parameters`), with the GUI's units.
fn parameters(deck: &Deck) -> Result<BTreeMap<String, f64>, DeckError> {
    let mut p: BTreeMap<String, f64> = [
        ("km", 1000.0),
        ("m", 1.0),
        ("cm", 0.01),
        ("mm", 0.001),
        ("um", 1e-6),
        ("mile", 1609.34),
        ("yard", 0.9144),
        ("ft", 0.3048),
        ("ins", 0.0254),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_owned(), v))
    .collect();
    let Some(j) = json(deck, "parameters")? else {
        return Ok(p);
    };
    let Some(vals) = j.get("parameters").and_then(Json::as_object) else {
        return Ok(p);
    };
    let order: Vec<String> = j
        .get("order")
        .and_then(Json::as_array)
        .map(|a| {
            a.iter()
                .filter_map(|s| s.as_str().map(str::to_owned))
                .collect()
        })
        .unwrap_or_else(|| vals.keys().cloned().collect());
    for name in order {
        let Some(v) = vals.get(&name) else { continue };
        let x = match v {
            Json::Number(n) => n.as_f64(),
            Json::Object(o) => o
                .get("eq")
                .and_then(Json::as_str)
                .and_then(|e| expr::eval(e, &p).ok()),
            _ => None,
        };
        if let Some(x) = x {
            p.insert(name, x);
        }
    }
    Ok(p)
}

struct Builder<'a> {
    deck: &'a Deck,
    dir: &'a Path,
    dict: &'a serde_json::Map<String, Json>,
    tree: &'a BTreeMap<String, Vec<String>>,
    params: BTreeMap<String, f64>,
}

impl Builder<'_> {
    fn err(&self, msg: String) -> DeckError {
        gui_err(self.deck, "geometry", msg)
    }
    fn entry(&self, name: &str) -> Result<&Json, DeckError> {
        self.dict.get(name).ok_or_else(|| {
            self.err(format!(
                "the tree names `{name}`, which geometry_dict lacks"
            ))
        })
    }
    fn geo_type(&self, name: &str) -> String {
        self.dict
            .get(name)
            .and_then(|e| e.get("geo_type"))
            .and_then(Json::as_str)
            .unwrap_or("?")
            .to_owned()
    }
    fn kind(&self, name: &str) -> String {
        self.dict
            .get(name)
            .and_then(|e| e.get("type"))
            .and_then(Json::as_str)
            .unwrap_or("")
            .to_ascii_lowercase()
    }
    /// The children of `name`, in the tree's order (the entry's own list without a tree).
    fn children(&self, name: &str) -> Vec<String> {
        if let Some(c) = self.tree.get(name) {
            return c.clone();
        }
        self.dict
            .get(name)
            .and_then(|e| e.get("children"))
            .and_then(Json::as_array)
            .map(|a| {
                a.iter()
                    .filter_map(|s| s.as_str().map(str::to_owned))
                    .collect()
            })
            .unwrap_or_default()
    }
    /// A number of the entry (a number or a GUI equation), or `default`.
    fn num(&self, name: &str, key: &str, default: f64) -> Result<f64, DeckError> {
        let e = self.entry(name)?;
        match e.get(key) {
            None | Some(Json::Null) => Ok(default),
            Some(Json::Number(n)) => Ok(n.as_f64().unwrap_or(default)),
            Some(Json::Bool(b)) => Ok(f64::from(u8::from(*b))),
            Some(Json::Object(o)) => {
                let eq = o.get("eq").and_then(Json::as_str).unwrap_or("");
                expr::eval(eq, &self.params)
                    .map_err(|m| self.err(format!("`{name}`.{key} = {eq}: {m}")))
            }
            Some(v) => Err(self.err(format!("`{name}`.{key} must be a number (got {v})"))),
        }
    }
    fn flag(&self, name: &str, key: &str, default: bool) -> Result<bool, DeckError> {
        Ok(self.num(name, key, f64::from(u8::from(default)))? != 0.0)
    }
    fn xyz(&self, name: &str, stem: &str, default: f64) -> Result<[f64; 3], DeckError> {
        Ok([
            self.num(name, &format!("{stem}x"), default)?,
            self.num(name, &format!("{stem}y"), default)?,
            self.num(name, &format!("{stem}z"), default)?,
        ])
    }
    fn stl_path(&self, name: &str) -> Result<PathBuf, DeckError> {
        let f = self
            .entry(name)?
            .get("filename")
            .and_then(Json::as_str)
            .ok_or_else(|| self.err(format!("`{name}` has no filename")))?;
        Ok(expand(f, self.dir))
    }
    /// Whether the GUI moves or flips the STL `name`.
    fn stl_moves(&self, name: &str) -> Result<bool, DeckError> {
        Ok(self.flag(name, "flipnormals", false)?
            || self.num(name, "scale", 1.0)? != 1.0
            || self.xyz(name, "rotation", 0.0)? != [0.0; 3]
            || self.xyz(name, "translation", 0.0)? != [0.0; 3])
    }
    fn unbuilt(&self, name: &str) -> DeckError {
        self.err(format!(
            "`{name}` (geo_type \"{}\", type \"{}\") is a GUI item polydem does not build: export the geometry from the MFiX GUI (Geometry pane: export, saving geometry.stl beside the deck)",
            self.geo_type(name),
            self.kind(name)
        ))
    }

    /// The triangle mesh of item `name` and what it is.
    fn mesh(&self, name: &str, depth: usize) -> Result<(MeshData, String), DeckError> {
        if depth > 64 {
            return Err(self.err(format!("the tree loops through `{name}`")));
        }
        match self.geo_type(name).as_str() {
            "stl" => {
                let path = self.stl_path(name)?;
                let mut m =
                    polydem_geometry::read_stl(&path).map_err(|source| DeckError::Geometry {
                        file: self.deck.file.clone(),
                        stl: path.display().to_string(),
                        err: Box::new(source),
                    })?;
                if self.flag(name, "flipnormals", false)? {
                    mesh::flip(&mut m);
                }
                let centre = if self.flag(name, "aboutorigin", false)? {
                    [0.0; 3]
                } else {
                    mesh::vertex_centroid(&m)
                };
                let s = self.num(name, "scale", 1.0)?;
                Placement {
                    centre,
                    scale: [s; 3],
                    rotation: self.xyz(name, "rotation", 0.0)?,
                    translation: self.xyz(name, "translation", 0.0)?,
                }
                .apply_to(&mut m);
                let rel = path
                    .strip_prefix(self.dir)
                    .map_or_else(|_| path.clone(), Path::to_owned);
                Ok((m, rel.display().to_string()))
            }
            "filter" => self.filter(name, depth),
            _ => Err(self.unbuilt(name)),
        }
    }

    fn only_child(&self, name: &str) -> Result<String, DeckError> {
        let c = self.children(name);
        match &c[..] {
            [one] => Ok(one.clone()),
            _ => Err(self.err(format!(
                "the filter `{name}` needs one input in the tree (has {})",
                c.len()
            ))),
        }
    }

    fn filter(&self, name: &str, depth: usize) -> Result<(MeshData, String), DeckError> {
        let child = self.only_child(name)?;
        match self.kind(name).as_str() {
            "sample_implicit" => {
                let f = self.implicit(&child, depth + 1)?;
                let bounds: Vec<f64> = self
                    .entry(&child)?
                    .get("bounds")
                    .and_then(Json::as_array)
                    .map(|a| a.iter().filter_map(Json::as_f64).collect())
                    .filter(|b: &Vec<f64>| b.len() == 6)
                    .unwrap_or_else(|| vec![-1.0, 1.0, -1.0, 1.0, -1.0, 1.0]);
                let mut lo = [0.0; 3];
                let mut hi = [0.0; 3];
                let mut n = [0; 3];
                for (a, ax) in ["x", "y", "z"].iter().enumerate() {
                    lo[a] = self.num(name, &format!("min{ax}"), bounds[2 * a])?;
                    hi[a] = self.num(name, &format!("max{ax}"), bounds[2 * a + 1])?;
                    let s = self.num(name, &format!("samples{ax}"), 40.0)?;
                    if !(2.0..=1000.0).contains(&s) || !(hi[a] > lo[a]) {
                        return Err(self.err(format!(
                            "the filter `{name}` samples {s} points from {} to {} on {ax} (2 to 1000 points on a positive extent)",
                            lo[a], hi[a]
                        )));
                    }
                    n[a] = s as usize;
                }
                let grid = Grid { lo, hi, n };
                let m = zero_surface(&grid, |p| f.value(p)).unwrap_or(MeshData {
                    vertices: Vec::new(),
                    triangles: Vec::new(),
                });
                if m.triangles.is_empty() {
                    return Err(self.err(format!(
                        "the filter `{name}` finds no surface of `{child}` in its sampling box"
                    )));
                }
                Ok((
                    m,
                    format!("`{child}` sampled on {}×{}×{} points", n[0], n[1], n[2]),
                ))
            }
            "transform" => {
                let (mut m, w) = self.mesh(&child, depth + 1)?;
                Placement {
                    centre: mesh::vertex_centroid(&m),
                    scale: self.xyz(name, "scale", 1.0)?,
                    rotation: self.xyz(name, "rotation", 0.0)?,
                    translation: self.xyz(name, "translate", 0.0)?,
                }
                .apply_to(&mut m);
                Ok((m, format!("{w}, transformed")))
            }
            "flip_normals" | "reverse_sense" => {
                let (mut m, w) = self.mesh(&child, depth + 1)?;
                let flip = if self.kind(name) == "flip_normals" {
                    self.flag(name, "flipnormals", true)?
                } else {
                    self.flag(name, "reversecells", false)?
                };
                if flip {
                    mesh::flip(&mut m);
                }
                Ok((m, format!("{w}, normals flipped")))
            }
            "clean" | "triangle" => self.mesh(&child, depth + 1),
            _ => Err(self.unbuilt(name)),
        }
    }

    /// The implicit function of item `name`.
    fn implicit(&self, name: &str, depth: usize) -> Result<Implicit, DeckError> {
        if depth > 64 {
            return Err(self.err(format!("the tree loops through `{name}`")));
        }
        match self.geo_type(name).as_str() {
            "implicit" => {
                let shape = match self.kind(name).as_str() {
                    "sphere" => Implicit::Sphere {
                        r: self.num(name, "radius", 1.0)?,
                    },
                    "box" => Implicit::Box {
                        size: [
                            self.num(name, "lengthx", 1.0)?,
                            self.num(name, "lengthy", 1.0)?,
                            self.num(name, "lengthz", 1.0)?,
                        ],
                    },
                    "cylinder" => Implicit::Cylinder {
                        r: self.num(name, "radius", 1.0)?,
                        h: self.num(name, "height", 1.0)?,
                    },
                    "cone" => Implicit::Cone {
                        r: self.num(name, "radius", 1.0)?,
                        h: self.num(name, "height", 1.0)?,
                    },
                    "quadric" => {
                        let d = [0.5, 1.0, 0.2, 0.0, 0.1, 0.0, 0.0, 0.2, 0.0, 0.0];
                        let mut a = [0.0; 10];
                        for (k, x) in a.iter_mut().enumerate() {
                            *x = self.num(name, &format!("a{k}"), d[k])?;
                        }
                        Implicit::Quadric { a }
                    }
                    _ => return Err(self.unbuilt(name)),
                };
                Ok(Implicit::Placed {
                    centre: self.xyz(name, "center", 0.0)?,
                    rotation: self.xyz(name, "rotation", 0.0)?,
                    shape: Box::new(shape),
                })
            }
            "boolean_implicit" => {
                let kids = self
                    .children(name)
                    .iter()
                    .map(|c| self.implicit(c, depth + 1))
                    .collect::<Result<Vec<_>, _>>()?;
                if kids.is_empty() {
                    return Err(self.err(format!("the boolean `{name}` has no children")));
                }
                Ok(match self.kind(name).as_str() {
                    "union" => Implicit::Union(kids),
                    "intersection" => Implicit::Intersection(kids),
                    _ => Implicit::Difference(kids),
                })
            }
            _ => Err(self.unbuilt(name)),
        }
    }
}
