//! polydem-checkpoint: the checkpoint file of a `dem-run`, from which a killed run restarts
//! and continues bit for bit as if it had never stopped.
//!
//! A checkpoint holds a [`Checkpoint`]: the run's complete state
//! ([`polydem_scene::RunState`]: particles with ω in the solver's order, pair and wall
//! springs, neighbour lists, inlets and their random streams, time, step, cadences,
//! counters) and where each output stood ([`Outputs`]), so that a restart cuts off what a
//! killed run wrote after it and continues each output from there.
//!
//! # File format, version 5 (version 2 added the outlets' and monitors' state, version 3 the
//! gathered state of a run on several ranks, version 4 the rigid particle groups, version 5
//! JKR's formed flag in each wall spring and in the gathered records' wall words: a file of an
//! earlier version is refused by its version)
//!
//! All integers little-endian.
//!
//! | offset | bytes | content |
//! |---|---|---|
//! | 0 | 8 | magic `PDEMCKPT` |
//! | 8 | 4 | format version (u32), [`VERSION`] |
//! | 12 | 32 | SHA-256 of the scene ([`scene_hash`]) |
//! | 44 | 8 | payload length L (u64) |
//! | 52 | L | payload: the [`Checkpoint`] in postcard's wire format (serde; postcard 1.x's format is specified and stable) |
//! | 52 + L | 4 | CRC-32 (IEEE, as zip and PNG) of bytes 0 .. 52 + L |
//!
//! A file of another format, a later version, a length that does not match (truncated or
//! extended), a checksum that does not match (a flipped bit), or a scene hash that is not
//! the current scene's is refused with an error naming the file and the reason, before
//! anything is decoded.
//!
//! A payload that passes these checks was still maybe edited and resealed (its length and
//! CRC-32 made right again) or written by a buggy writer: what it holds is checked again
//! where it is restored, against the run it goes into (`Run::restore_state` in
//! polydem-scene, the solver's `state_check.rs`), and refused with the field named
//! (`SceneError::State`, `SolverError::State`) before any of it is taken.
//!
//! [`write`] is atomic: the file is written as `FILE.tmp`, synced, renamed over `FILE` and
//! the folder synced, so a kill at any instant leaves either the previous checkpoint or the
//! new one, whole.

use std::fs::File;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use polydem_scene::{RunState, Scene};
use serde::{Deserialize, Serialize};
use sha2::Digest as _;

/// The format version this build writes and reads.
pub const VERSION: u32 = 5;

const MAGIC: &[u8; 8] = b"PDEMCKPT";
const HEAD: usize = 52;

/// Why a checkpoint could not be written or read. An I/O error is printed in the message and
/// not chained as the [`source`](std::error::Error::source), so a chain of causes names it once.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// Reading or writing the file failed.
    #[error("checkpoint {path}: {err}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        err: std::io::Error,
    },
    /// Not a polydem checkpoint.
    #[error("checkpoint {path}: not a polydem checkpoint (no PDEMCKPT header)")]
    NotACheckpoint {
        /// The file.
        path: PathBuf,
    },
    /// Written by another format version.
    #[error("checkpoint {path}: format version {found}, this dem-run reads version {VERSION}")]
    Version {
        /// The file.
        path: PathBuf,
        /// Its version.
        found: u32,
    },
    /// Shorter or longer than its header says.
    #[error(
        "checkpoint {path}: truncated or extended: {found} bytes where the header says {expected}"
    )]
    Length {
        /// The file.
        path: PathBuf,
        /// Bytes the header announces.
        expected: u64,
        /// Bytes found.
        found: u64,
    },
    /// The checksum does not match: the file is corrupted.
    #[error("checkpoint {path}: corrupted (CRC-32 {found:08x}, the file says {expected:08x})")]
    Checksum {
        /// The file.
        path: PathBuf,
        /// Stored checksum.
        expected: u32,
        /// Computed checksum.
        found: u32,
    },
    /// Written by a run of another scene.
    #[error(
        "checkpoint {path}: written for another scene (scene hash {found}, this scene's is {expected}); \
         restart with the scene and --seed the checkpoint was written with"
    )]
    OtherScene {
        /// The file.
        path: PathBuf,
        /// This scene's hash (hex).
        expected: String,
        /// The file's (hex).
        found: String,
    },
    /// The payload does not decode (a bug, or a file edited with a matching checksum).
    #[error("checkpoint {path}: cannot decode: {msg}")]
    Decode {
        /// The file.
        path: PathBuf,
        /// postcard's message.
        msg: String,
    },
    /// A scene file for the hash could not be read.
    #[error("checkpoint: reading {path} for the scene hash: {err}")]
    Scene {
        /// The file.
        path: PathBuf,
        /// Why.
        err: std::io::Error,
    },
}

/// Where each output stood when the checkpoint was written (polydem-output's
/// `OutputSet::positions` fills it in and continues each output from it).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Outputs {
    /// Bytes of the histogram CSV (`--hist`).
    pub hist_bytes: Option<u64>,
    /// Snapshots (`--snapshots`): frames written, bytes of `frames.csv`.
    pub snapshots: Option<(u64, u64)>,
    /// ParaView frames (`--vtk`): time and file of each.
    pub vtk: Option<Vec<(f64, String)>>,
    /// Bytes of the recording (`--rrd`) after its last flush, and its recording id.
    pub rrd: Option<(u64, String)>,
    /// Monitor CSVs (`--monitors`): per monitor, its file and bytes written.
    pub monitors: Option<Vec<(String, u64)>>,
}

/// The content of a checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// The run's state.
    pub run: RunState,
    /// Where the outputs stood.
    pub outputs: Outputs,
}

/// The hash a checkpoint is tied to: SHA-256 of the effective scene as TOML, with the run's
/// end time, thread count, checkpoint interval and stability-guard limits left out (a
/// restart may change them: results do not depend on them), followed by the bytes of its STL file if it has one.
///
/// # Errors
/// [`CheckpointError::Scene`] when the STL cannot be read.
pub fn scene_hash(scene: &Scene) -> Result<[u8; 32], CheckpointError> {
    let mut f = scene.file().clone();
    f.run.end_time = 0.0;
    f.run.threads = 1;
    f.output.checkpoint_interval = None;
    // The guard's limits change nothing a run computes until they stop it: a run stopped by
    // the guard may continue from its last checkpoint with a raised limit.
    f.run.max_overlap = None;
    f.run.energy_tolerance = None;
    f.run.guard_interval = None;
    let mut h = sha2::Sha256::new();
    h.update(toml::to_string(&f).unwrap_or_default().as_bytes());
    if let Some(p) = scene.stl_path() {
        let bytes = std::fs::read(&p).map_err(|source| CheckpointError::Scene {
            path: p.clone(),
            err: source,
        })?;
        h.update(&bytes);
    }
    Ok(h.finalize().into())
}

fn hex(h: &[u8]) -> String {
    h.iter().map(|b| format!("{b:02x}")).collect()
}

/// The file's bytes for `ck` under scene hash `hash`.
pub fn encode(hash: &[u8; 32], ck: &Checkpoint) -> Vec<u8> {
    let payload = postcard::to_stdvec(ck).unwrap_or_default();
    let mut out = Vec::with_capacity(HEAD + payload.len() + 4);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(hash);
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&payload);
    let crc = crc32fast::hash(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

/// Decode the bytes of checkpoint file `path`, checking format, version, length, checksum
/// and scene hash in that order.
///
/// # Errors
/// The [`CheckpointError`] of the first check that fails.
pub fn decode(path: &Path, bytes: &[u8], hash: &[u8; 32]) -> Result<Checkpoint, CheckpointError> {
    let path = path.to_owned();
    if bytes.len() < 8 || &bytes[..8] != MAGIC {
        return Err(CheckpointError::NotACheckpoint { path });
    }
    let found = bytes.len() as u64;
    if bytes.len() < HEAD + 4 {
        return Err(CheckpointError::Length {
            path,
            expected: (HEAD + 4) as u64,
            found,
        });
    }
    let u32_at =
        |k: usize| u32::from_le_bytes([bytes[k], bytes[k + 1], bytes[k + 2], bytes[k + 3]]);
    let version = u32_at(8);
    if version != VERSION {
        return Err(CheckpointError::Version {
            path,
            found: version,
        });
    }
    let mut len8 = [0u8; 8];
    len8.copy_from_slice(&bytes[44..52]);
    let expected = (HEAD as u64 + 4).saturating_add(u64::from_le_bytes(len8));
    if found != expected {
        return Err(CheckpointError::Length {
            path,
            expected,
            found,
        });
    }
    let body = bytes.len() - 4;
    let stored = u32_at(body);
    let crc = crc32fast::hash(&bytes[..body]);
    if crc != stored {
        return Err(CheckpointError::Checksum {
            path,
            expected: stored,
            found: crc,
        });
    }
    if &bytes[12..44] != hash {
        return Err(CheckpointError::OtherScene {
            path,
            expected: hex(hash),
            found: hex(&bytes[12..44]),
        });
    }
    postcard::from_bytes(&bytes[HEAD..body]).map_err(|e| CheckpointError::Decode {
        path,
        msg: e.to_string(),
    })
}

/// Read checkpoint `path` of the scene with hash `hash` (see [`decode`]).
///
/// # Errors
/// [`CheckpointError::Io`] when it cannot be read, else as [`decode`].
pub fn read(path: &Path, hash: &[u8; 32]) -> Result<Checkpoint, CheckpointError> {
    let bytes = std::fs::read(path).map_err(|source| CheckpointError::Io {
        path: path.to_owned(),
        err: source,
    })?;
    decode(path, &bytes, hash)
}

/// Write `ck` to `path` atomically (see the crate docs); returns the bytes written.
///
/// # Errors
/// [`CheckpointError::Io`]; the previous checkpoint at `path`, if any, is intact then.
pub fn write(path: &Path, hash: &[u8; 32], ck: &Checkpoint) -> Result<u64, CheckpointError> {
    let io = |source| CheckpointError::Io {
        path: path.to_owned(),
        err: source,
    };
    let bytes = encode(hash, ck);
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    {
        let mut f = File::create(&tmp).map_err(io)?;
        f.write_all(&bytes).map_err(io)?;
        f.sync_all().map_err(io)?;
    }
    std::fs::rename(&tmp, path).map_err(io)?;
    // The rename itself is durable once the folder is synced.
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if let Ok(d) = File::open(dir) {
        d.sync_all().ok();
    }
    Ok(bytes.len() as u64)
}
