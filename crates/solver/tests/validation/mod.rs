mod common;
mod hertz;
mod integrate;
mod lsd;
mod stability;
mod walls;
