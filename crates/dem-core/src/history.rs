//! Per-contact state of a law with history ([`ContactLaw::History`]), kept aligned with the
//! neighbour list: one value per candidate pair and per particle–wall candidate, in list
//! order. A rebuild carries every value whose pair is still a candidate over to its new
//! position (both lists are sorted, so one merge); new candidates start at the default. The
//! kernel resets a value whenever its pair does not touch.
//!
//! [`ContactLaw::History`]: crate::law::ContactLaw::History

use crate::neighbors::WallCandidate;

/// The history of every candidate contact of a world.
#[derive(Clone, Debug, Default)]
pub(crate) struct ContactHistory<H> {
    /// Neighbour-list version (rebuild count) the values are aligned with.
    version: Option<u64>,
    pair_keys: Vec<[u32; 2]>,
    /// One value per candidate pair, in list order.
    pub pairs: Vec<H>,
    wall_keys: Vec<[u32; 2]>,
    /// One value per wall candidate, in list order.
    pub walls: Vec<H>,
    spare_keys: Vec<[u32; 2]>,
    spare_values: Vec<H>,
}

impl<H: Copy + Default> ContactHistory<H> {
    /// Forgets every value (after the particles were edited: indices may have changed).
    pub fn clear(&mut self) {
        self.version = None;
        self.pair_keys.clear();
        self.pairs.clear();
        self.wall_keys.clear();
        self.walls.clear();
    }

    /// Renumbers the particles of every key after a removal (`map[old]` is the new index,
    /// `None` if removed; increasing where kept, so the keys stay sorted) and drops the keys
    /// of removed particles. The values of the remaining contacts are kept.
    pub fn renumber(&mut self, map: &[Option<u32>]) {
        let new = |i: u32| map.get(i as usize).copied().flatten();
        let keep = |keys: &mut Vec<[u32; 2]>, values: &mut Vec<H>, second_is_particle| {
            let mut w = 0;
            for r in 0..keys.len() {
                let [a, b] = keys[r];
                let b_new = if second_is_particle { new(b) } else { Some(b) };
                if let (Some(a), Some(b)) = (new(a), b_new) {
                    keys[w] = [a, b];
                    values[w] = values[r];
                    w += 1;
                }
            }
            keys.truncate(w);
            values.truncate(w);
        };
        keep(&mut self.pair_keys, &mut self.pairs, true);
        keep(&mut self.wall_keys, &mut self.walls, false);
        self.version = None;
    }

    /// Aligns the values with the candidate lists of neighbour-list version `version`.
    pub fn align(&mut self, version: u64, pairs: &[[u32; 2]], walls: &[WallCandidate]) {
        if self.version == Some(version) {
            return;
        }
        carry(
            &mut self.pair_keys,
            &mut self.pairs,
            pairs.iter().copied(),
            &mut self.spare_keys,
            &mut self.spare_values,
        );
        carry(
            &mut self.wall_keys,
            &mut self.walls,
            walls.iter().map(|c| [c.particle, c.wall]),
            &mut self.spare_keys,
            &mut self.spare_values,
        );
        self.version = Some(version);
    }
}

/// Replaces `keys`/`values` by `new_keys` with the values carried over where a key persists.
/// Both key lists are sorted (lexicographically), so one forward pass finds every match.
fn carry<H: Copy + Default>(
    keys: &mut Vec<[u32; 2]>,
    values: &mut Vec<H>,
    new_keys: impl Iterator<Item = [u32; 2]>,
    spare_keys: &mut Vec<[u32; 2]>,
    spare_values: &mut Vec<H>,
) {
    spare_keys.clear();
    spare_values.clear();
    let mut k = 0;
    for key in new_keys {
        debug_assert!(
            spare_keys.last().is_none_or(|last| *last < key),
            "unsorted list"
        );
        while k < keys.len() && keys[k] < key {
            k += 1;
        }
        let value = if k < keys.len() && keys[k] == key {
            values[k]
        } else {
            H::default()
        };
        spare_keys.push(key);
        spare_values.push(value);
    }
    std::mem::swap(keys, spare_keys);
    std::mem::swap(values, spare_values);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_follow_their_pairs_across_a_rebuild() {
        let mut h = ContactHistory::<f64>::default();
        h.align(1, &[[0, 1], [0, 4], [2, 3]], &[]);
        assert_eq!(h.pairs, [0.0; 3]);
        h.pairs = vec![1.0, 2.0, 3.0];
        // [0, 4] leaves, [1, 2] and [3, 5] arrive
        h.align(2, &[[0, 1], [1, 2], [2, 3], [3, 5]], &[]);
        assert_eq!(h.pairs, [1.0, 0.0, 3.0, 0.0]);
        // the same version is already aligned: nothing moves
        h.pairs[1] = 7.0;
        h.align(2, &[[0, 1], [1, 2], [2, 3], [3, 5]], &[]);
        assert_eq!(h.pairs, [1.0, 7.0, 3.0, 0.0]);
        let walls = |v: &[[u32; 2]]| -> Vec<WallCandidate> {
            v.iter()
                .map(|&[particle, wall]| WallCandidate { particle, wall })
                .collect()
        };
        h.align(3, &[], &walls(&[[0, 0], [0, 2], [5, 1]]));
        h.walls = vec![4.0, 5.0, 6.0];
        h.align(4, &[], &walls(&[[0, 2], [5, 0], [5, 1]]));
        assert_eq!(h.walls, [5.0, 0.0, 6.0]);
        assert!(h.pairs.is_empty());
        h.clear();
        h.align(4, &[[0, 1]], &[]);
        assert_eq!(h.pairs, [0.0]);
    }
}
