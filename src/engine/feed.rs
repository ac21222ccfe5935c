//! Which items a process runs, and in what order: the executor asks its [`Feed`] for the next
//! item whenever it has room. [`InOrder`] hands out a fixed list (every item, or one static
//! shard's); [`super::claims::Claims`] takes items one by one through claim files shared with
//! other processes.

use std::time::Duration;

/// The feed's answer to "what next?".
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Next {
    /// Run this item (an index into the run's item list).
    Item(usize),
    /// Nothing to start now, but there may be later (items held by other live processes):
    /// ask again after this long.
    Wait(Duration),
    /// Nothing left for this process.
    End,
}

/// A source of items for [`super::exec::execute`].
pub trait Feed {
    /// The next item to start.
    fn next(&mut self) -> Next;
    /// Called once per started item when every node of it is resolved (`ok`: all hit or
    /// computed), before the run's own `ItemDone` handling (which may save the manifest
    /// listing the item, and so commit what this feed was told).
    fn finished(&mut self, _item: usize, _ok: bool) {}
    /// On cancellation: the items this feed would still have handed out (reported as
    /// cancelled), and the feed stops.
    fn abandon(&mut self) -> Vec<usize>;
}

/// A fixed list of items, in order.
#[derive(Clone, Debug)]
pub struct InOrder {
    order: Vec<usize>,
    pos: usize,
}

impl InOrder {
    /// Every item of a run of `n` items, in input order.
    pub fn all(n: usize) -> Self {
        Self::new((0..n).collect())
    }

    /// These items, in this order.
    pub fn new(order: Vec<usize>) -> Self {
        Self { order, pos: 0 }
    }
}

impl Feed for InOrder {
    fn next(&mut self) -> Next {
        match self.order.get(self.pos) {
            Some(&i) => {
                self.pos += 1;
                Next::Item(i)
            }
            None => Next::End,
        }
    }

    fn abandon(&mut self) -> Vec<usize> {
        let rest = self.order[self.pos..].to_vec();
        self.pos = self.order.len();
        rest
    }
}
