//! What a run starts from: the scene (a TOML scene file, or an MFiX deck translated by
//! polydem-mfix, with its log lines and its particle_input.dat) and the initial particles
//! given with `--init`.

use std::fs::File;
use std::io::{BufReader, IsTerminal as _, Read};
use std::path::Path;

use anyhow::{Context as _, Result};
use polydem_cli::usage;
use polydem_core::ParticleTable;
use polydem_scene::Scene;

/// The particles CSV `p` (`-`: stdin, which must not be a terminal).
pub fn read_init(p: &Path) -> Result<ParticleTable> {
    if p.as_os_str() == "-" {
        let stdin = std::io::stdin();
        if stdin.is_terminal() {
            return Err(usage(
                "--init -: pipe a particles CSV in (seed-lattice … | dem-run SCENE --init -)",
            ));
        }
        let mut text = Vec::new();
        stdin
            .lock()
            .read_to_end(&mut text)
            .context("reading particles from stdin")?;
        Ok(ParticleTable::read_csv(&text[..], "<stdin>")?)
    } else {
        let f = File::open(p).with_context(|| format!("opening {}", p.display()))?;
        Ok(ParticleTable::read_csv(
            BufReader::new(f),
            &p.display().to_string(),
        )?)
    }
}

/// A TOML scene, or an MFiX deck (by extension) with its log lines, its translation as
/// TOML and its particle_input.dat particles.
pub struct Loaded {
    /// The scene.
    pub scene: Scene,
    /// A deck's notes and the keywords it does not use, as log lines.
    pub lines: Vec<String>,
    /// A deck's translation as TOML.
    pub toml: Option<String>,
    /// A deck's particle_input.dat particles.
    pub initial: Option<ParticleTable>,
    /// The deck says `ppo = .True.` (MFiX's pre-processing only).
    pub preprocess_only: bool,
}

/// Load `path`: a deck when it ends in `.mfx`, else a scene file.
pub fn load_scene(path: &Path) -> Result<Loaded> {
    let is_deck = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("mfx"));
    if !is_deck {
        return Ok(Loaded {
            scene: Scene::load(path)?,
            lines: Vec::new(),
            toml: None,
            initial: None,
            preprocess_only: false,
        });
    }
    let t = polydem_mfix::load(path)?;
    let mut lines: Vec<String> = t.notes.iter().map(|n| format!("deck: {n}")).collect();
    for (why, keys) in &t.irrelevant {
        lines.push(format!("deck: not used ({why}): {}", keys.join(", ")));
    }
    Ok(Loaded {
        scene: t.to_scene()?,
        lines,
        toml: Some(t.scene_toml()?),
        initial: t.initial,
        preprocess_only: t.preprocess_only,
    })
}
