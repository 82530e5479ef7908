//! The Bevy layer: conversion between Bevy meshes and the kernel (the one
//! file that knows both), and, in the issues to come, the plugin's components,
//! messages and systems. Nothing geometric is decided here.

pub mod convert;
