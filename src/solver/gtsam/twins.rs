//! The C++ twins of the fields the GTSAM backend solves on, kept across solves.
//!
//! A graph holds its field's C++ copy by shared pointer, and building that copy means copying
//! the whole grid (216 MB for a 300³ field). Batches and the leave-one-out evaluation run many
//! solves on one `Arc<Field>`, as a GPMP2 user builds a field once and passes it to every solve,
//! so each field's twin is made on its first solve and reused by every later one. The field
//! itself knows nothing of this: the cache is keyed by the `Arc`'s allocation, and holds the
//! field only weakly, so the twin of a dropped field is freed at the next lookup.

use crate::scene::cpp::CppField;
use crate::scene::field::Field;
use crate::scene::SceneError;
use std::sync::{Arc, Mutex, PoisonError, Weak};

/// A field's twin, and the field it copies.
struct Twin {
    /// Weak, so that the cache keeps no field alive; while it exists, the allocation (and so
    /// the address that identifies the field) cannot be reused for another field.
    field: Weak<Field>,
    cpp: Arc<CppField>,
}

/// The twins made so far, few (one per field alive in the process).
static TWINS: Mutex<Vec<Twin>> = Mutex::new(Vec::new());

/// The C++ twin of `field`, made on the first call for this `Arc` (or any clone of it) and the
/// same one afterwards; a field copied into another `Arc` gets its own. Twins are made under
/// the cache's lock, so that concurrent solves on one field make it once.
pub fn cpp_twin(field: &Arc<Field>) -> Result<Arc<CppField>, SceneError> {
    // The cache only ever holds complete entries, so a panic elsewhere leaves it usable.
    let mut twins = TWINS.lock().unwrap_or_else(PoisonError::into_inner);
    twins.retain(|twin| twin.field.strong_count() > 0);
    if let Some(twin) = twins
        .iter()
        .find(|twin| std::ptr::eq(twin.field.as_ptr(), Arc::as_ptr(field)))
    {
        return Ok(Arc::clone(&twin.cpp));
    }
    let cpp = Arc::new(CppField::new(field)?);
    twins.push(Twin {
        field: Arc::downgrade(field),
        cpp: Arc::clone(&cpp),
    });
    Ok(cpp)
}
